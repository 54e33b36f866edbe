"""Batch verdicts unchanged by optimisation: frozen results and a plain reference.

``FROZEN`` holds, for every case below (a few thousand sampled grasps of each kind:
pointed, flat and mixed tips, round and concave tips, huge stiffnesses and radii, rigid,
sticking and unloaded contacts, spatial grasps), the status counts, a checksum of the
status and dof codes, and the margin, relative margin and tolerance of a few grasps of
each status, as :func:`graspnb.assess_many` gave them before the batch verdicts were
made faster (printed by ``python tests/model/test_verdict_regression.py``; regenerate it
only for a deliberate change of the verdict). Separately, the margins of the cases
without rigid contacts are checked against the smallest eigenvalue of K_tot about the
centroid, assembled from the public stiffness matrices by plain linear algebra.
"""

from __future__ import annotations

import dataclasses
import zlib
from math import inf

import numpy as np
import pytest

from graspnb import assess_many
from graspnb.model.friction import StickingGraspArray
from graspnb.model.grasp import GraspArray
from graspnb.model.spatial import SpatialGraspArray, from_planar
from graspnb.model.stability import STATUSES, assess_variants
from graspnb.studies import ellipsoids, spatial_survey
from graspnb.studies.survey import sample_grasps

M = 3000


def _sampled(tips, contacts=3, seed=0, m=M, **kwargs):
    return sample_grasps(tips, contacts, m, seed, **kwargs).grasps


def _round_tips(grasps, rng):
    """The same points with random finite curvatures: convex, concave, nearly cancelling."""
    shape = grasps.preload.shape
    ka = rng.choice([-1.0, 1.0], shape, p=[0.2, 0.8]) / np.exp(rng.uniform(-3, 6, shape))
    kb = np.abs(ka) * np.exp(rng.uniform(-2, 2, shape)) + np.where(ka < 0, -ka, 0.0)
    kb = np.where(ka < 0, -ka * (1 + np.exp(rng.uniform(-12, 0, shape))), kb)
    return grasps.replace(finger_curvature=ka, object_curvature=kb)


def _huge(grasps, rng):
    """Springs up to 1e100 times stiffer, and tips of radii up to 1e300 mm, here and there."""
    shape = grasps.preload.shape
    k = grasps.stiffness * np.where(rng.random(shape) < 0.3, 10.0 ** rng.uniform(0, 100, shape),
                                    1.0)
    radius = 10.0 ** rng.uniform(-300, 300, shape)
    round_ = rng.random(shape) < 0.4
    ka = np.where(round_, 1.0 / radius, grasps.finger_curvature)
    kb = np.where(round_, 0.0, grasps.object_curvature)
    return grasps.replace(stiffness=k, finger_curvature=ka, object_curvature=kb)


def _partly_rigid(grasps, rng):
    shape = grasps.preload.shape
    return grasps.replace(stiffness=np.where(rng.random(shape) < 0.4, np.inf, grasps.stiffness))


def _with_unloaded(grasps, rng, extra):
    """``extra`` more contacts with zero preload, at random points and directions."""
    m = len(grasps)
    angle = rng.uniform(0, 2 * np.pi, (m, extra))
    pointed = rng.random((m, extra)) < 0.5
    return GraspArray(
        np.concatenate([grasps.position, rng.uniform(-30, 30, (m, extra, 2))], axis=1),
        np.concatenate([grasps.direction, np.stack([np.cos(angle), np.sin(angle)], -1)], axis=1),
        np.concatenate([grasps.finger_curvature, np.where(pointed, np.inf, 0.0)], axis=1),
        np.concatenate([grasps.object_curvature, np.where(pointed, 0.0, np.inf)], axis=1),
        np.concatenate([grasps.stiffness, np.exp(rng.uniform(0, 4, (m, extra)))], axis=1),
        np.concatenate([grasps.preload, np.zeros((m, extra))], axis=1))


def _sticking(grasps, rng, rotational):
    shape = grasps.preload.shape
    kt = grasps.stiffness * np.exp(rng.uniform(np.log(0.01), 0, shape))
    kr = np.exp(rng.uniform(0, 8, shape)) if rotational else np.inf
    return StickingGraspArray.from_grasps(grasps, kt, kr, rng.random(shape) < 0.8)


def _ellipsoids(seed, m, radius, rigid=0.0, huge=0.0):
    rng = np.random.default_rng(seed)
    g = spatial_survey.sample_geometry(rng, m)
    k = g.stiffness.copy()
    k = np.where(rng.random(k.shape) < huge, k * 10.0 ** rng.uniform(0, 60, k.shape), k)
    k = np.where(rng.random(k.shape) < rigid, np.inf, k)
    return ellipsoids.ellipsoid_grasp(g.semi_axes, g.rotation, np.zeros((m, 3)), g.points,
                                      radius, k, g.preload, equilibrium_tolerance=1e-8)


def _ellipsoids_mixed(seed, m):
    """Tips of two random principal radii (cylinders, saddles, sharp edges) in random axes."""
    rng = np.random.default_rng(seed)
    g = spatial_survey.sample_geometry(rng, m)
    radii = rng.choice([0.0, 2.0, 5.0, 20.0, np.inf], (m, 6, 2))
    axis = rng.normal(size=(m, 6, 3))
    return ellipsoids.ellipsoid_grasp(g.semi_axes, g.rotation, np.zeros((m, 3)), g.points,
                                      radii, g.stiffness, g.preload, finger_direction=axis,
                                      equilibrium_tolerance=1e-8)


def _spatial_unloaded(seed, m):
    """Ellipsoid grasps with a seventh finger of zero preload at the first one's antipode
    turned a little (a point on the surface, free to separate)."""
    base = _ellipsoids(seed, m, 3.0)
    rng = np.random.default_rng(seed + 1)
    extra = -base.position[:, :1] * (1 + 1e-3 * rng.random((m, 1, 1)))
    return SpatialGraspArray(np.concatenate([base.position, extra], axis=1),
                             np.concatenate([base.direction, -base.direction[:, :1]], axis=1),
                             np.concatenate([base.finger_radii, base.finger_radii[:, :1]], 1),
                             np.concatenate([base.object_radii, base.object_radii[:, :1]], 1),
                             np.concatenate([base.stiffness, base.stiffness[:, :1]], axis=1),
                             np.concatenate([base.preload, np.zeros((m, 1))], axis=1),
                             equilibrium_tolerance=1e-8)


def _rng(seed):
    return np.random.default_rng(seed)


CASES = {
    "mixed": lambda: _sampled("mixed", seed=1),
    "pointed": lambda: _sampled("pointed", seed=2),
    "flat": lambda: _sampled("flat", seed=3),
    "mixed-5-central": lambda: _sampled("mixed", 5, seed=4, m=2000, distribution="central"),
    "round": lambda: _round_tips(_sampled("pointed", 4, seed=5), _rng(5)),
    "huge": lambda: _huge(_sampled("mixed", 4, seed=6), _rng(6)),
    "huge-round": lambda: _huge(_round_tips(_sampled("mixed", 3, seed=7), _rng(7)), _rng(70)),
    "rigid": lambda: _sampled("mixed", 4, seed=8, stiffness="rigid"),
    "rigid-3": lambda: _sampled("pointed", 3, seed=9, stiffness="rigid"),
    "partly-rigid": lambda: _partly_rigid(_sampled("mixed", 4, seed=10), _rng(10)),
    "partly-rigid-huge": lambda: _huge(_partly_rigid(_round_tips(_sampled("mixed", 5, seed=11),
                                                                 _rng(11)), _rng(12)), _rng(13)),
    "unloaded-1": lambda: _with_unloaded(_sampled("mixed", seed=14), _rng(14), 1),
    "unloaded-2": lambda: _with_unloaded(_sampled("pointed", seed=15), _rng(15), 2),
    "unloaded-rigid": lambda: _partly_rigid(_with_unloaded(_sampled("flat", seed=16), _rng(16),
                                                           2), _rng(17)),
    "sticking": lambda: _sticking(_sampled("mixed", seed=18), _rng(18), False),
    "sticking-rotational": lambda: _sticking(_round_tips(_sampled("mixed", 4, seed=19),
                                                         _rng(19)), _rng(20), True),
    "sticking-rigid": lambda: _sticking(_sampled("pointed", seed=21, stiffness="rigid"),
                                        _rng(21), False),
    "spatial-pointed": lambda: _ellipsoids(22, 1500, 0.0),
    "spatial-round": lambda: _ellipsoids(23, 1500, 5.0),
    "spatial-flat": lambda: _ellipsoids(24, 1500, np.inf),
    "spatial-mixed-axes": lambda: _ellipsoids_mixed(25, 1500),
    "spatial-rigid-huge": lambda: _ellipsoids(26, 1500, 5.0, rigid=0.2, huge=0.2),
    "spatial-unloaded": lambda: _spatial_unloaded(27, 1500),
    "spatial-planar": lambda: from_planar(_sampled("mixed", 4, seed=28, m=1500)),
    "spatial-planar-huge": lambda: from_planar(_huge(_partly_rigid(_sampled("mixed", 4, seed=29,
                                                                            m=1500), _rng(29)),
                                                     _rng(30))),
}

#: The cases whose relative margins and tolerances are compared closely.
SHARP = {name for name in CASES if "huge" not in name and name != "spatial-planar"}

#: Statuses as codes, in the order of STATUSES.
CODES = {name: i for i, name in enumerate(STATUSES)}


def summary(v) -> tuple:
    """``(counts, crc, sample)``: the number of each status (in the order of STATUSES), a
    checksum of the status and dof codes, and ``(index, margin, relative_margin,
    tolerance)`` of the first, middle and last grasp of each status."""
    codes = np.array([CODES[s] for s in v.status], dtype=np.uint8)
    check = zlib.crc32(codes.tobytes() + v.dof.astype(np.int8).tobytes())
    picks = []
    for code in range(len(STATUSES)):
        at = np.flatnonzero(codes == code)
        picks += at[np.linspace(0, at.size - 1, min(at.size, 3)).astype(int)].tolist()
    sample = tuple((int(i), float(v.margin[i]), float(v.relative_margin[i]),
                    float(v.tolerance[i])) for i in sorted(set(picks)))
    return tuple(int(np.sum(codes == c)) for c in range(len(STATUSES))), check, sample


# ---------------------------------------------------------------------------------------
# Printed by this file (see the module's notes) at c7ea2b8, before the batch verdicts were
# made faster.

FROZEN = {
    'mixed': ((945, 0, 2055, 0, 0), 670026138, (
        (0, -0.11890179665914725, -0.2705013649158898,
         3.867845410223197e-14),
        (6, 0.09093566989913994, 0.4176954876683147,
         5.524046380765864e-14),
        (1499, -0.10902987686414853, -0.22419325201903345,
         4.716984814085116e-14),
        (1503, 0.04338825815106633, 0.10871283508078645,
         3.9889327312677385e-14),
        (2997, -0.05238313473444722, -0.16889330403993996,
         3.940802317744147e-14),
        (2999, 0.11441457636318392, 0.19909171121963648,
         4.986737212269236e-14),
    )),
    'pointed': ((3000, 0, 0, 0, 0), 3842789229, (
        (0, 0.0749873149462198, 0.16369635869200977,
         6.217363608753792e-14),
        (1499, 0.3190522523609434, 0.7517751873604183,
         5.3720158708212424e-14),
        (2999, 0.29765551405082025, 0.5586965152167068,
         5.090171510827249e-14),
    )),
    'flat': ((0, 0, 3000, 0, 0), 2191920740, (
        (0, -0.02852170184884524, -0.17237682221656275,
         5.728950014796128e-14),
        (1499, -0.18699949714208508, -0.5029138153723993,
         4.0523889786280776e-14),
        (2999, -0.2444335647676238, -0.6976203633924423,
         3.639241139006561e-14),
    )),
    'mixed-5-central': ((1620, 0, 380, 0, 0), 2895368202, (
        (0, 0.24981666194376875, 0.27209650679598923,
         8.858651281321784e-14),
        (8, -0.32694317812075535, -0.4470323282584499,
         6.989620250724269e-14),
        (940, -0.35247226509984797, -0.5922027692681697,
         9.183449620230388e-14),
        (1011, 4.874766989599478, 0.9532438707095281,
         9.418071450009217e-14),
        (1995, -0.423149229952778, -0.43606367869045387,
         8.002890056326613e-14),
        (1999, 0.994567263729134, 0.6063707104426387,
         1.6015192264296904e-13),
    )),
    'round': ((1752, 0, 1248, 0, 0), 3821453435, (
        (0, -5.663668068920919, -0.1444869524453217,
         9.649668071695241e-14),
        (4, 3.0538513562074034, 4.455328920911979e-05,
         8.611370213816187e-09),
        (1479, 5.575092300236518, 0.0027456940904724957,
         4.248413700986627e-10),
        (1519, -26.547811387805933, -0.00968674918836169,
         2.1032809892825183e-09),
        (2998, 34.65733202207563, 0.3628370171144619,
         8.840991164733059e-13),
        (2999, -0.7317792871665768, -0.021737976365437513,
         2.3296099359672235e-13),
    )),
    'huge': ((1553, 0, 27, 1420, 0), 342415932, (
        (0, 2.130562788456582, 0.25623442819366266,
         1.4581312592885486e-13),
        (2, 39.367976765598534, -1.1102230246251565e-16,
         8.839921228148138e-14),
        (417, -0.32737781811856953, -0.2897588025261153,
         1.8689363647582386e-13),
        (1494, 0.6184865204168856, 7.204739848095604e-06,
         3.219691262728834e-13),
        (1507, -3.631251084779174e+257, -2.3111135221866437e-16,
         1.328907217507942e-13),
        (1544, -0.029220539330303552, -0.0006725868124692917,
         1.8102707470179512e-13),
        (2777, -0.010953061665910674, -0.011883297667433167,
         6.159982880028941e-14),
        (2998, -0.16081794864653207, -2.220446049250313e-16,
         8.678192207370314e-14),
        (2999, 2.52336314760066, 0.44963034303123006,
         1.6549850084665083e-13),
    )),
    'huge-round': ((1142, 0, 988, 870, 0), 1748969356, (
        (0, -3.7012588081007887, -0.20345185478430539,
         1.3876626207673156e-13),
        (1, 7.9817732837000275, 0.8830962733634377,
         1.0503921876434007e-13),
        (3, -0.10883010015570957, 2.220446049250313e-16,
         8.70470773712869e-14),
        (1475, 1.3873975736296902, 0.2887582081867813,
         4.76424140933395e-13),
        (1482, -63.63905672586618, -0.9269343205006404,
         8.249801463470048e-14),
        (1527, -2.325883917745942e+136, 0.0,
         6.908307946002872e-14),
        (2988, -0.010680121294923812, -5.551115123125783e-17,
         3.933985361299579e-09),
        (2997, -1.6191143267247274, -0.13304519686399416,
         2.015645408371938e-13),
        (2999, 11.06739057735664, 0.08986401965035257,
         4.010213040529744e-14),
    )),
    'rigid': ((0, 3000, 0, 0, 0), 582069856, (
        (0, inf, inf,
         0.0),
        (1499, inf, inf,
         0.0),
        (2999, inf, inf,
         0.0),
    )),
    'rigid-3': ((3000, 0, 0, 0, 0), 4100731811, (
        (0, 0.32877579458358563, 0.6937685931603172,
         3.7051007480402406e-14),
        (1499, 0.2707178111369365, 0.554083502165987,
         3.5717631984835135e-14),
        (2999, 0.3586681328695516, 0.6436354361158984,
         3.833427338876701e-14),
    )),
    'partly-rigid': ((2367, 555, 78, 0, 0), 903556968, (
        (0, 1.1607034372849268, 0.6043629525912422,
         6.870687864685591e-14),
        (1, -0.046533866262858804, -0.05125069110383665,
         6.680891823426492e-14),
        (7, inf, inf,
         0.0),
        (1352, -0.1490417275824864, -0.23356434320518113,
         5.5377485425065454e-14),
        (1493, 6.504265336967845, 0.8388944964156708,
         9.698371963556114e-14),
        (1576, inf, inf,
         0.0),
        (2994, -0.4150949647290368, -0.6050759155366447,
         8.320548091107776e-14),
        (2996, 0.11037925132395551, 0.17291718361471436,
         5.5992778494160086e-14),
        (2999, inf, inf,
         0.0),
    )),
    'partly-rigid-huge': ((1439, 913, 72, 576, 0), 900398133, (
        (0, inf, inf,
         0.0),
        (1, 45.16941576919491, 0.3133577495185772,
         7.537819173730043e-12),
        (12, -1.2541141275282797e+204, -1.1102230246251565e-16,
         4.175049985587024e-12),
        (46, -0.14518981299681577, -0.03747657092564357,
         6.96791175707945e-14),
        (1261, -115.90693825930737, -0.8884879594780936,
         7.807884061361045e-14),
        (1482, inf, inf,
         0.0),
        (1495, 6.988530078762455e+124, 0.9999999999999998,
         5.948570668188093e-14),
        (1568, -4.716160886713573, -5.551115123125783e-17,
         1.315271513797389e-13),
        (2878, -48.06837585800846, -0.5561629677195541,
         5.807905204194831e-14),
        (2992, 0.0, 0.0,
         3.760588996292798e-09),
        (2998, 6.922432897398972e+152, 1.0,
         5.701856949633969e-14),
        (2999, inf, inf,
         0.0),
    )),
    'unloaded-1': ((978, 0, 2022, 0, 0), 2635717662, (
        (0, -0.17873619202946522, -0.46797778056223954,
         1.0002970459968959e-13),
        (1, 0.06326030044945112, 0.18061654519257983,
         5.973115475958546e-14),
        (1476, -0.3038108954592348, -0.6984402874872578,
         8.980779270645139e-14),
        (1563, 0.13960553470919357, 0.3805675507204998,
         4.8986032278769474e-14),
        (2995, 0.15982191462239043, 0.3888168658158503,
         6.331407370763822e-14),
        (2999, -0.10573429208458242, -0.27436785792052576,
         5.278242021278475e-14),
    )),
    'unloaded-2': ((3000, 0, 0, 0, 0), 3842789229, (
        (0, 0.22811251156506435, 0.637694154118923,
         7.299521892662213e-14),
        (1499, 0.1086886204633721, 0.3673637911113767,
         6.18435992757237e-14),
        (2999, 0.21361612472744043, 0.42724471957695487,
         7.675080026027556e-14),
    )),
    'unloaded-rigid': ((0, 0, 69, 0, 2931), 3771172214, (
        (0, inf, inf,
         0.0),
        (72, -0.16177888390311343, -0.3607039850243295,
         8.142908914215081e-14),
        (1204, -0.07936227969152597, -0.07921220984706417,
         1.2247090326320919e-13),
        (1505, 17.23270188972034, 0.9505637317883385,
         7.640075369778403e-14),
        (2976, -0.07605099236992252, -0.1151422321227915,
         9.733091448950334e-14),
        (2999, 16.111163040033667, 0.949384634805229,
         9.549191887711531e-14),
    )),
    'sticking': ((2774, 0, 226, 0, 0), 152622485, (
        (0, 0.07505045525667178, 0.1348305302277696,
         6.745545130259714e-14),
        (8, -0.3581913701995591, -0.8291039911422818,
         3.757090350156795e-14),
        (1406, -0.12274651174090359, -0.2260999683437602,
         7.020705071208545e-14),
        (1504, 6.138102569494338, 0.9018473373662234,
         9.894242170671992e-14),
        (2975, -0.18014907057936264, -0.2730955386073967,
         7.85250903224477e-14),
        (2999, 3.952785671421856, 0.8527942011321362,
         7.832265929959435e-14),
    )),
    'sticking-rotational': ((2751, 0, 249, 0, 0), 451537330, (
        (0, 6.705928795561722, 0.8041496268248717,
         3.759937105364639e-09),
        (63, -17.49550602952385, -0.5741980905325728,
         4.992252960312345e-14),
        (1448, -42.662698987021905, -0.8494144238854048,
         3.050973145203609e-11),
        (1502, 28.306038149004166, 0.9775805442848263,
         8.581612565177431e-12),
        (2982, -2.013347006599756, -0.42238757796379683,
         8.430973778925281e-14),
        (2999, 20.493308966688314, 0.037773006379177035,
         8.255865238795926e-11),
    )),
    'sticking-rigid': ((22, 2978, 0, 0, 0), 1270435884, (
        (0, inf, inf,
         0.0),
        (453, 0.3145697839476464, 0.6939440922835955,
         3.641583924302712e-14),
        (1495, inf, inf,
         0.0),
        (1975, 0.34005307747198416, 0.8619978890192928,
         3.461010369637859e-14),
        (2868, 0.2523053235962565, 0.4085841044451744,
         4.406365391986173e-14),
        (2999, inf, inf,
         0.0),
    )),
    'spatial-pointed': ((527, 0, 973, 0, 0), 1508015364, (
        (0, -0.0021231815206832405, -0.00046804145181643104,
         1.0341390693204167e-13),
        (4, 0.09609526341423011, 0.02792424594069746,
         1.2307382034361657e-13),
        (711, 0.0027394022498080928, 0.00046433202931804135,
         7.60634792282536e-14),
        (776, -1.737144054432255, -0.1673952109010337,
         7.589326644056469e-14),
        (1495, 0.12122172296861013, 0.029184142481417506,
         7.49483178575915e-14),
        (1499, -0.0009471703208739972, -0.00017849664317188022,
         6.439881949419373e-14),
    )),
    'spatial-round': ((687, 0, 813, 0, 0), 1952394072, (
        (0, 0.07062729443530316, 0.013623140271085486,
         6.74365306097484e-14),
        (1, -0.12335191208877015, -0.004479758932143901,
         7.727497500583902e-14),
        (694, 0.11809859099355001, 0.009470443904727713,
         6.836173711930989e-14),
        (794, -1.0408498527393608, -0.08971263637636738,
         7.196454235756094e-14),
        (1495, -1.6583864669650417, -0.22210749274519342,
         1.4878698568430664e-13),
        (1499, 0.06843969123819357, 0.009339010027905695,
         6.709683060037635e-14),
    )),
    'spatial-flat': ((1262, 0, 238, 0, 0), 806923566, (
        (0, -0.05016810635343173, -0.0007206783638127941,
         7.842299023195657e-14),
        (1, 0.22084453702031617, 0.005526988028156633,
         6.571179210803406e-14),
        (741, -0.12677556840940704, -0.008606378892695445,
         9.122481858145782e-14),
        (751, 2.959113264313319, 0.06848388827700927,
         1.0207159819487672e-13),
        (1495, -0.08771695279678929, -0.006335129782928981,
         7.053856278142456e-14),
        (1499, 0.33596273932751003, 0.004898879059953954,
         1.1960935832484208e-13),
    )),
    'spatial-mixed-axes': ((820, 0, 680, 0, 0), 3228211165, (
        (0, -0.030007308021192, -0.016659210976967122,
         1.1670389656628243e-13),
        (1, 0.02815087557207656, 0.003979042566639313,
         1.2003758822359778e-13),
        (731, -0.08448121419526256, -0.00860059800877773,
         6.528268520460105e-13),
        (764, 0.17916980775927577, 0.006327461753619268,
         1.0936474440921842e-13),
        (1496, -0.29790807992821905, -0.011498206504254914,
         7.588663409545623e-14),
        (1499, 0.03842966474269336, 0.0033402941565192786,
         8.979542247439931e-14),
    )),
    'spatial-rigid-huge': ((680, 0, 726, 94, 0), 2008964649, (
        (0, -0.48451063172532094, -0.006918914554396993,
         2.554845394494354e-13),
        (3, 0.1113786269365925, 0.0035381252355156205,
         2.5186295077519297e-13),
        (27, -0.10585675703911712, -2.758356251090318e-12,
         5.2216987548500596e-12),
        (647, 0.10653989400192646, 6.834331108608633e-17,
         1.4636560020438452e-13),
        (723, -0.0037822822916255524, -5.7576630454730264e-05,
         1.9569060235777753e-13),
        (771, 0.15926251984931086, 0.008141226765630387,
         1.6721724536626148e-13),
        (1484, 0.44113062244563944, 5.945244296867713e-14,
         1.3406659413865415e-13),
        (1498, 0.051596028996315914, 0.001598293410483198,
         2.2161070511298275e-13),
        (1499, -1.0598376967755777e+37, -0.005337658770893901,
         1.59028871251471e-13),
    )),
    'spatial-unloaded': ((511, 0, 989, 0, 0), 3781474834, (
        (0, -0.13679988675501106, -0.03246159431136742,
         1.2546351180475367e-13),
        (3, 0.03639958401060905, 0.006868132792843215,
         1.2647559266505043e-13),
        (744, 0.0569683727353464, 0.006850123160501702,
         8.210383262201526e-14),
        (755, -0.037634950235353744, -0.023969292582081823,
         8.011548739016294e-14),
        (1497, -0.6296781770607842, -0.12013212417175927,
         1.0228505183379201e-13),
        (1499, 0.05549560257528318, 0.0069732100698942714,
         7.873571263216949e-14),
    )),
    'spatial-planar': ((0, 0, 100, 1400, 0), 3488208547, (
        (0, -5.011236017289617e-32, -2.1455135792642633e-18,
         2.101929639990535e-09),
        (8, -0.015201871483369713, -0.012223718343882925,
         1.2415179853172299e-09),
        (730, -0.16334297143022014, -0.09715019325985473,
         5.519019323308477e-10),
        (750, -2.310199568590649e-33, -1.2874157376358564e-19,
         4.5275367653217553e-10),
        (1481, -0.20437951568364385, -0.003152647197235197,
         2.862074517082348e-08),
        (1499, -4.3887730642088786e-32, -1.6463787342258321e-18,
         1.5806706051063086e-09),
    )),
    'spatial-planar-huge': ((29, 0, 4, 1467, 0), 1655186557, (
        (0, 3.8187272509135587e-28, 6.64025112423395e-14,
         5.858762090553581e-09),
        (7, 0.07750743765261259, 0.05795867232100857,
         1.02395500936261e-13),
        (112, -0.1615473285379956, -0.14868037309045873,
         7.091946226926304e-09),
        (177, -0.2072635599534312, -0.2144509433154852,
         3.625974692921082e-09),
        (748, 7.88041501641778e-31, 7.428878435740624e-16,
         3.446060285982246e-09),
        (839, 0.20492752486078397, 0.3162069003031391,
         8.573454699206073e-14),
        (851, -0.1638698965089967, -0.00875113251405056,
         5.341050325999552e-10),
        (1461, 0.04276114576641171, 0.03766703798925403,
         9.401997441609563e-14),
        (1499, -1.6957303655709262e-32, -1.9582162369783465e-17,
         1.9462612162967493e-06),
    )),
}


#: Frozen verdicts that were wrong, and are corrected: ``case: (frozen status, status,
#: grasps)``. Planar grasps in space (from_planar) leave the z translation exactly free (no
#: contact resists it), so none of them is stable; the frozen code called these 29 stable,
#: having taken a rolling term of up to 1e210 N mm (tip radii of 1e160 mm and more) to act on
#: the free motions through the rounding (about 1e-17) of their basis, which rigid contacts
#: had left with no part of it. The rank of the stiff rows on the free motions is now judged
#: against the rows themselves (graspnb.model.definiteness._reduced).
CORRECTED = {"spatial-planar-huge": ("stable", "marginal", (
    7, 76, 108, 138, 157, 230, 250, 288, 310, 316, 361, 524, 793, 805, 839, 925, 946, 992,
    1021, 1107, 1176, 1264, 1283, 1366, 1368, 1393, 1402, 1427, 1461))}


@pytest.mark.parametrize("name", sorted(CASES))
def test_verdicts_are_the_frozen_ones(name):
    """The same statuses and dofs, and the same numbers to rounding.

    Margins within 1e-9 of their value or 1e-12 of the grasp's largest eigenvalue (the
    rounding of K: where huge springs or tip radii meet soft ones, the smallest eigenvalue
    of a marginal grasp is rounding, and so is that of K there). Relative margins within
    1e-9 and tolerances within 1 % (they include the asymmetry that rounding leaves in the
    preload terms' sum, which any other order of the sums changes) where the verdict is
    decided, in the cases without huge terms or free motions (``SHARP``): elsewhere the
    basis of the motions is partly any orthonormal basis of a subspace (the null space of
    stiff rows, the eigenvectors of springs that vanish to rounding beside huge ones, the
    free z translation of planar grasps in space), and the equilibrated margin, unlike its
    sign, and its bound depend on the basis.
    """
    grasps = CASES[name]()
    v = assess_many(grasps)
    status = v.status.copy()
    if name in CORRECTED:
        before, now, at = CORRECTED[name]
        assert np.all(status[list(at)] == now)
        status[list(at)] = before
    counts, check, _ = summary(dataclasses.replace(v, status=status))
    want_counts, want_check, sample = FROZEN[name]
    assert counts == want_counts
    assert check == want_check
    for i, margin, relative, tolerance in sample:
        if status[i] != v.status[i]:
            continue
        scale = np.max(np.abs(v.eigenvalues[i]), where=np.isfinite(v.eigenvalues[i]),
                       initial=0.0)
        np.testing.assert_allclose(v.margin[i], margin, rtol=1e-9, atol=1e-12 * scale)
        if name in SHARP and v.status[i] in ("stable", "unstable"):
            np.testing.assert_allclose(v.relative_margin[i], relative, rtol=0,
                                       atol=1e-9 * max(1.0, abs(relative)))
            np.testing.assert_allclose(v.tolerance[i], tolerance, rtol=1e-2, atol=0)
    # The verdict alone decides the same, and leaves the spectrum out.
    alone = assess_many(grasps, spectrum=False)
    np.testing.assert_array_equal(alone.status, v.status)
    np.testing.assert_array_equal(alone.relative_margin, v.relative_margin)
    np.testing.assert_array_equal(alone.tolerance, v.tolerance)
    assert np.all(np.isnan(alone.margin[np.isfinite(v.margin)]))


def test_planar_grasps_in_space_are_never_stable():
    """Nothing resists their z translation (the reason for CORRECTED)."""
    for name in ("spatial-planar", "spatial-planar-huge"):
        v = assess_many(CASES[name]())
        assert not np.any(v.stable)


@pytest.mark.parametrize("name", ["mixed", "round", "huge-round", "partly-rigid", "sticking",
                                  "unloaded-rigid"])
def test_variants_are_the_verdicts_of_each(name):
    """assess_variants (the paired survey's shared work) gives assess_many's verdicts."""
    base = CASES[name]()
    rng = np.random.default_rng(1)
    shape = base.preload.shape
    # All made by replace (which normalises the directions again, to the same bits).
    variants = [base.replace(), base.replace(finger_curvature=np.inf, object_curvature=0.0),
                base.replace(finger_curvature=0.0, object_curvature=np.inf),
                _round_tips(base, rng)]
    for spectrum in (True, False):
        for v, w in zip(assess_variants(variants, spectrum), variants, strict=True):
            u = assess_many(w, spectrum)
            np.testing.assert_array_equal(v.status, u.status)
            for field in ("dof", "margin", "relative_margin", "tolerance", "eigenvalues",
                          "modes"):
                np.testing.assert_array_equal(getattr(v, field), getattr(u, field))
    assert shape == variants[-1].preload.shape


def _about_centroid(grasps):
    """S with q_O = S q_c: q_c the verdict's coordinates about the centroid (translations,
    and L dtheta in the plane or J^(1/2) phi in space), q_O the motion about O."""
    p = grasps.position
    c = p.mean(axis=1)
    arms = p - c[:, None]
    m, n, dim = p.shape
    if dim == 2:
        length = np.sqrt(np.mean(np.sum(arms**2, axis=-1), axis=1))
        S = np.zeros((m, 3, 3))
        S[:, 0, 0] = S[:, 1, 1] = 1.0
        S[:, 0, 2], S[:, 1, 2] = c[:, 1] / length, -c[:, 0] / length
        S[:, 2, 2] = 1.0 / length
        return S
    J = (np.sum(arms**2, axis=-1).mean(axis=1)[:, None, None] * np.eye(3)
         - np.einsum("mni,mnj->mij", arms, arms) / n)
    j, U = np.linalg.eigh(J)
    root_inv = (U / np.sqrt(j)[:, None, :]) @ np.swapaxes(U, 1, 2)
    cross = np.zeros((m, 3, 3))
    cross[:, 0, 1], cross[:, 0, 2], cross[:, 1, 2] = -c[:, 2], c[:, 1], -c[:, 0]
    cross -= np.swapaxes(cross, 1, 2)
    S = np.zeros((m, 6, 6))
    S[:, :3, :3] = np.eye(3)
    S[:, :3, 3:] = cross @ root_inv
    S[:, 3:, 3:] = root_inv
    return S


@pytest.mark.parametrize("name", ["mixed", "pointed", "flat", "mixed-5-central", "round",
                                  "sticking", "sticking-rotational", "spatial-pointed",
                                  "spatial-round", "spatial-flat", "spatial-mixed-axes"])
def test_margins_are_the_smallest_eigenvalue_of_k_tot(name):
    """Plain linear algebra on the public K_tot: the margin, and every clear sign."""
    grasps = CASES[name]()
    v = assess_many(grasps)
    S = _about_centroid(grasps)
    K = np.swapaxes(S, 1, 2) @ grasps.stiffness_matrices() @ S
    K = 0.5 * (K + np.swapaxes(K, 1, 2))
    direct = np.linalg.eigvalsh(K)
    size = np.max(np.abs(direct), axis=1)
    assert np.all(v.dof == K.shape[1])
    np.testing.assert_allclose(v.margin, direct[:, 0], rtol=0, atol=1e-11 * size.max())
    np.testing.assert_allclose(v.eigenvalues, direct, rtol=0, atol=1e-11 * size.max())
    clear = np.abs(direct[:, 0]) > 1e-6 * size
    assert np.array_equal(v.stable[clear], direct[clear, 0] > 0)


def _print_frozen():
    """Print FROZEN as source, one case a block."""
    print("FROZEN = {")
    for name, make in CASES.items():
        counts, check, sample = summary(assess_many(make()))
        print(f"    {name!r}: ({counts}, {check}, (")
        for row in sample:
            print(f"        ({row[0]}, {row[1]!r}, {row[2]!r},")
            print(f"         {row[3]!r}),")
        print("    )),")
    print("}")


if __name__ == "__main__":
    _print_frozen()
