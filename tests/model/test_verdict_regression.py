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
# Printed by this file (see the module's notes). First at c7ea2b8, before the batch
# verdicts were made faster; they were unchanged by it but for 29 planar grasps in space
# that had been called stable: nothing resists their z translation (the frozen code took a
# rolling term of up to 1e210 N mm to act on the free motions through the rounding of
# their basis; the rank of the stiff rows on the free motions is now judged against the
# rows themselves, graspnb.model.definiteness._reduced). Printed again after the merge
# with the decisions beyond second order (unloaded contacts, zero directions), which
# change verdicts on purpose: at the commit before that merge (1fb7a86) the same cases
# gave the same counts and checksums, except where springs or radii 1e8 times the rest or
# more are now left marginal rather than expanded (huge, huge-round, partly-rigid-huge).

FROZEN = {
    'mixed': ((945, 0, 2055, 0, 0, 0, 0, 0), 670026138, (
        (0, -0.11890179665914734, -0.2705013649158897,
         3.867845410223193e-14),
        (6, 0.09093566989913998, 0.4176954876683145,
         5.5244960345550974e-14),
        (1499, -0.10902987686414849, -0.22419325201903348,
         4.717057035627181e-14),
        (1503, 0.04338825815106635, 0.10871283508078645,
         3.989294047898662e-14),
        (2997, -0.052383134734447195, -0.16889330403994013,
         3.940165661312222e-14),
        (2999, 0.11441457636318392, 0.19909171121963654,
         4.9864848274643565e-14),
    )),
    'pointed': ((3000, 0, 0, 0, 0, 0, 0, 0), 3842789229, (
        (0, 0.07498731494621982, 0.1636963586920098,
         6.21644625105485e-14),
        (1499, 0.3190522523609433, 0.751775187360418,
         5.3721803045075096e-14),
        (2999, 0.29765551405082064, 0.5586965152167068,
         5.0902975261377844e-14),
    )),
    'flat': ((0, 0, 3000, 0, 0, 0, 0, 0), 2191920740, (
        (0, -0.028521701848845258, -0.1723768222165627,
         5.730167565251592e-14),
        (1499, -0.18699949714208486, -0.5029138153723993,
         4.0524615180152584e-14),
        (2999, -0.24443356476762373, -0.6976203633924424,
         3.63887256706812e-14),
    )),
    'mixed-5-central': ((1620, 0, 380, 0, 0, 0, 0, 0), 2895368202, (
        (0, 0.2498166619437686, 0.2720965067959893,
         8.858650865371297e-14),
        (8, -0.32694317812075574, -0.4470323282584502,
         6.987739861843395e-14),
        (940, -0.3524722650998482, -0.59220276926817,
         9.183295149196449e-14),
        (1011, 4.874766989599482, 0.9532438707095279,
         9.418050129119402e-14),
        (1995, -0.42314922995277837, -0.4360636786904538,
         8.001677958668858e-14),
        (1999, 0.9945672637291344, 0.6063707104426388,
         1.6014980434149086e-13),
    )),
    'round': ((1752, 0, 1248, 0, 0, 0, 0, 0), 3821453435, (
        (0, -5.663668068920916, -0.14448695244532175,
         9.65328456154592e-14),
        (4, 3.0538513562158642, 4.455328920909095e-05,
         8.611370216100337e-09),
        (1479, 5.575092300237276, 0.002745694090472441,
         4.248414388035217e-10),
        (1519, -26.547811387806476, -0.009686749188361933,
         2.103281071233305e-09),
        (2998, 34.65733202207568, 0.36283701711446203,
         8.841131886661376e-13),
        (2999, -0.7317792871665759, -0.02173797636543748,
         2.329924736520018e-13),
    )),
    'huge': ((1553, 0, 27, 1420, 0, 0, 0, 0), 342415932, (
        (0, 2.1305627884565825, 0.2562344281936628,
         1.458131259288548e-13),
        (2, 0.0, 1.1102230246251565e-16,
         8.839921228148138e-14),
        (417, -0.32737781811856953, -0.289758802526115,
         1.8687902342887117e-13),
        (1494, 0.6184865204170816, 7.204739848182025e-06,
         3.219691254841578e-13),
        (1507, 0.0, 0.0,
         1.3289072175079423e-13),
        (1544, -0.029220539330310658, -0.0006725868124691781,
         1.8102688343714794e-13),
        (2777, -0.01095306166591073, -0.011883297667433226,
         6.159982880028942e-14),
        (2998, -0.16081794864653204, -1.1102230246251565e-16,
         8.678192207370314e-14),
        (2999, 2.523363147600658, 0.44963034303123,
         1.6550486122513997e-13),
    )),
    'huge-round': ((1142, 0, 988, 870, 0, 0, 0, 0), 1748969356, (
        (0, -3.7012588081007887, -0.20345185478430544,
         1.387666313784069e-13),
        (1, 7.9817732837000275, 0.8830962733634375,
         1.0503921876548346e-13),
        (3, 0.0, 1.1102230246251565e-16,
         8.704707737128691e-14),
        (1475, 1.38739757362969, 0.288758208186781,
         4.764855375065939e-13),
        (1482, -63.63905672586618, -0.9269343205006404,
         8.246061451743053e-14),
        (1527, -2.325883917745942e+136, -2.220446049250313e-16,
         6.908307946002872e-14),
        (2988, -9.85050154909862e+114, -1.1102230246251565e-16,
         3.933985361299579e-09),
        (2997, -1.6191143267247305, -0.13304519686399432,
         2.015584943562304e-13),
        (2999, 11.06739057735664, 0.08986401965035257,
         4.010213040529744e-14),
    )),
    'rigid': ((0, 3000, 0, 0, 0, 0, 0, 0), 582069856, (
        (0, inf, inf,
         0.0),
        (1499, inf, inf,
         0.0),
        (2999, inf, inf,
         0.0),
    )),
    'rigid-3': ((3000, 0, 0, 0, 0, 0, 0, 0), 4100731811, (
        (0, 0.3287757945835856, 0.6937685931603172,
         3.70510074804024e-14),
        (1499, 0.27071781113693666, 0.5540835021659871,
         3.5717631984835135e-14),
        (2999, 0.3586681328695516, 0.6436354361158981,
         3.8334273388767005e-14),
    )),
    'partly-rigid': ((2367, 555, 78, 0, 0, 0, 0, 0), 903556968, (
        (0, 1.1607034372849272, 0.6043629525912423,
         6.87068786468559e-14),
        (1, -0.04653386626285886, -0.05125069110383671,
         6.68089182342649e-14),
        (7, inf, inf,
         0.0),
        (1352, -0.14904172758248646, -0.2335643432051812,
         5.5377485425065454e-14),
        (1493, 6.504265336967842, 0.8388944964156708,
         9.698355973950186e-14),
        (1576, inf, inf,
         0.0),
        (2994, -0.4150949647290371, -0.6050759155366451,
         8.320548091107761e-14),
        (2996, 0.11037925132395553, 0.17291718361471428,
         5.59927784941601e-14),
        (2999, inf, inf,
         0.0),
    )),
    'partly-rigid-huge': ((1439, 913, 72, 576, 0, 0, 0, 0), 900398133, (
        (0, inf, inf,
         0.0),
        (1, 45.1694157691949, 0.3133577495185773,
         7.537819173730043e-12),
        (12, 0.0, -1.1102230246251565e-16,
         4.175049985587024e-12),
        (46, -0.14518981299681588, -0.0374765709256436,
         6.96791175707945e-14),
        (1261, -115.90693825930737, -0.8884879594780936,
         7.807884061361045e-14),
        (1482, inf, inf,
         0.0),
        (1495, 6.988530078762455e+124, 0.9999999999999998,
         5.948570668188093e-14),
        (1568, -4.716160886713569, -1.1102230246251565e-16,
         1.315271513797389e-13),
        (2878, -48.06837585800849, -0.5561629677195542,
         5.807905204194833e-14),
        (2992, 0.0, -1.1102230246251565e-16,
         3.760588996292797e-09),
        (2998, 6.92243289739897e+152, 1.0,
         5.701856949633969e-14),
        (2999, inf, inf,
         0.0),
    )),
    'unloaded-1': ((978, 0, 2022, 0, 0, 0, 0, 0), 2635717662, (
        (0, -0.23987209998826126, -0.688447005578963,
         5.2148858122145457e-14),
        (1, 0.06326030044945116, 0.18061654519257989,
         5.973115475958546e-14),
        (1476, -0.35409805908326014, -0.8185491540855425,
         5.854561728333511e-14),
        (1563, 0.13960553470919354, 0.3805675507205,
         4.898226218317052e-14),
        (2995, 0.15982191462239062, 0.3888168658158507,
         6.330984868103244e-14),
        (2999, -0.10573429208458235, -0.27436785792052576,
         5.2782423339197355e-14),
    )),
    'unloaded-2': ((3000, 0, 0, 0, 0, 0, 0, 0), 3842789229, (
        (0, 0.22811251156506446, 0.6376941541189232,
         7.299257569360881e-14),
        (1499, 0.10868862046337219, 0.3673637911113768,
         6.18431143502154e-14),
        (2999, 1.1788143554324362, 0.7956494799125546,
         1.541300218608925e-13),
    )),
    'unloaded-rigid': ((961, 93, 1946, 0, 0, 0, 0, 0), 3478992741, (
        (0, -0.24757500865403373, -0.5015015468693935,
         6.049852186129403e-14),
        (1, 1.0919979828772453, 0.5659700682793526,
         1.2667017576411966e-13),
        (11, inf, inf,
         0.0),
        (1389, inf, inf,
         0.0),
        (1491, -0.2744992402490676, -0.5824572098323856,
         6.335544024535045e-14),
        (1519, 0.526652605596564, 0.4265477323619654,
         1.1226459023449476e-13),
        (2959, inf, inf,
         0.0),
        (2998, 1.3225987926974143, 0.8191001244093841,
         9.108760482692152e-14),
        (2999, -0.29813413082788204, -0.5656899392637843,
         6.154275186243858e-14),
    )),
    'sticking': ((2774, 0, 226, 0, 0, 0, 0, 0), 152622485, (
        (0, 0.07505045525667184, 0.13483053022776958,
         6.746154982761281e-14),
        (8, -0.3581913701995592, -0.8291039911422824,
         3.759827083873624e-14),
        (1406, -0.12274651174090366, -0.2260999683437602,
         7.021267349990045e-14),
        (1504, 6.13810256949434, 0.9018473373662236,
         9.894159880318766e-14),
        (2975, -0.18014907057936244, -0.2730955386073967,
         7.852362211162935e-14),
        (2999, 3.9527856714218585, 0.8527942011321367,
         7.83227109460557e-14),
    )),
    'sticking-rotational': ((2751, 0, 249, 0, 0, 0, 0, 0), 451537330, (
        (0, 6.705928795561725, 0.8041496268248717,
         3.759937105364638e-09),
        (63, -17.495506029523852, -0.5741980905325729,
         4.9899780986094486e-14),
        (1448, -42.6626989870219, -0.8494144238854041,
         3.0509656559263664e-11),
        (1502, 28.306038149004184, 0.9775805442848272,
         8.581612651275071e-12),
        (2982, -2.013347006599757, -0.42238757796379695,
         8.4310963825448e-14),
        (2999, 20.493308966688296, 0.037773006379177014,
         8.255862715399814e-11),
    )),
    'sticking-rigid': ((22, 2978, 0, 0, 0, 0, 0, 0), 1270435884, (
        (0, inf, inf,
         0.0),
        (453, 0.31456978394764634, 0.6939440922835954,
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
    'spatial-pointed': ((527, 0, 973, 0, 0, 0, 0, 0), 1508015364, (
        (0, -0.0021231815206835484, -0.00046804145181663097,
         1.0341391014035618e-13),
        (4, 0.09609526341422792, 0.0279242459406971,
         1.2307625988983517e-13),
        (711, 0.002739402249808357, 0.0004643320293180854,
         7.60660615226621e-14),
        (776, -1.7371440544322552, -0.16739521090103382,
         7.587628338093215e-14),
        (1495, 0.12122172296861054, 0.02918414248141757,
         7.495082158174104e-14),
        (1499, -0.0009471703208741183, -0.00017849664317190267,
         6.440116535280748e-14),
    )),
    'spatial-round': ((687, 0, 813, 0, 0, 0, 0, 0), 1952394072, (
        (0, 0.07062729443530319, 0.01362314027108548,
         6.743918444537789e-14),
        (1, -0.12335191208877021, -0.004479758932143917,
         7.727943768671742e-14),
        (694, 0.11809859099355029, 0.009470443904727717,
         6.836756425446912e-14),
        (794, -1.040849852739362, -0.08971263637636756,
         7.195970817238353e-14),
        (1495, -1.6583864669650419, -0.22210749274519354,
         1.4877628529667618e-13),
        (1499, 0.06843969123819413, 0.00933901002790576,
         6.710051185094177e-14),
    )),
    'spatial-flat': ((1262, 0, 238, 0, 0, 0, 0, 0), 806923566, (
        (0, -0.05016810635343182, -0.0007206783638127935,
         7.842347394090051e-14),
        (1, 0.2208445370203162, 0.005526988028156634,
         6.571619686873657e-14),
        (741, -0.1267755684094072, -0.008606378892695455,
         9.122159335200165e-14),
        (751, 2.959113264313326, 0.06848388827700927,
         1.0207013576957035e-13),
        (1495, -0.08771695279678887, -0.006335129782928943,
         7.054028695688238e-14),
        (1499, 0.33596273932750903, 0.004898879059953936,
         1.1961448064455965e-13),
    )),
    'spatial-mixed-axes': ((820, 0, 680, 0, 0, 0, 0, 0), 3228211165, (
        (0, -0.030007308021205954, -0.016659210976981764,
         1.1671407102125062e-13),
        (1, 0.028150875572076416, 0.003979042566639304,
         1.2004093079469275e-13),
        (731, -0.08448121419526428, -0.008600598008777226,
         6.528268170571212e-13),
        (764, 0.1791698077592743, 0.006327461753619298,
         1.0936604353141947e-13),
        (1496, -0.29790807992821905, -0.011498206504255004,
         7.58958702905425e-14),
        (1499, 0.03842966474269309, 0.003340294156519257,
         8.979210787666107e-14),
    )),
    'spatial-rigid-huge': ((680, 0, 726, 94, 0, 0, 0, 0), 2008964649, (
        (0, -0.4845106317253135, -0.006918914554396871,
         2.554823440448626e-13),
        (3, 0.11137862693658741, 0.0035381252355153664,
         2.518691150545347e-13),
        (27, -0.10574360159550544, -2.757914576180859e-12,
         5.221698754850005e-12),
        (647, 0.0, 7.507869092913256e-17,
         1.463454583476871e-13),
        (723, -0.003782282291606729, -5.7576630454253194e-05,
         1.9568974354230388e-13),
        (771, 0.1592625198493129, 0.006576872950060145,
         3.037637216872152e-13),
        (1484, 0.0, 5.950795411990839e-14,
         1.340670846123051e-13),
        (1498, 0.05159602899631945, 0.0015982934104831646,
         2.2161463161610323e-13),
        (1499, -8.633280105371344e+37, -0.00892196503695291,
         1.4026613250558545e-13),
    )),
    'spatial-unloaded': ((511, 0, 989, 0, 0, 0, 0, 0), 3781474834, (
        (0, -0.15396998304560086, -0.03570714749729678,
         1.1986361087523888e-13),
        (3, 0.036399584010608915, 0.006868132792843246,
         1.2646426407724926e-13),
        (744, 0.056968372735346114, 0.006850123160501621,
         8.210050803704873e-14),
        (755, -0.0376370974849499, -0.023970625811722403,
         8.021931528331041e-14),
        (1497, -0.6518679876492378, -0.12726089200385696,
         1.036831660205037e-13),
        (1499, 0.055495602575283125, 0.006973210069894265,
         7.873801483913762e-14),
    )),
    'spatial-planar': ((0, 0, 101, 0, 0, 0, 0, 1399), 4105254297, (
        (0, -3.72426617958222e-32, -1.5945095448547717e-18,
         2.10820573554725e-09),
        (8, -0.015201871483369768, -0.012223718343882964,
         1.2281681998225418e-09),
        (730, -0.16334297143022009, -0.09715019325985352,
         5.37472405827585e-10),
        (751, -1.132768136562256e-32, -2.690002899277727e-19,
         2.910321118504342e-10),
        (1481, -0.20437951568364401, -0.0031526471972351993,
         2.7521062506818083e-08),
        (1499, -4.5519700475532924e-32, -1.7075994988762545e-18,
         1.4747008772303103e-09),
    )),
    'spatial-planar-huge': ((0, 0, 4, 1391, 0, 0, 0, 105), 1075249119, (
        (0, 0.0, 6.640840443977422e-14,
         5.985046075766932e-09),
        (17, -3.572118605455935e-33, -2.0240045344423366e-17,
         5.539640388016561e-09),
        (112, -0.16154732853799564, -0.14868037309045867,
         4.814427115585676e-09),
        (177, -0.2072635599534311, -0.2144509433154851,
         5.767607101056012e-09),
        (713, -6.010694804882836e-33, -6.304810595958365e-19,
         1.0876104304994624e-09),
        (754, -8.466719794440597e-33, -1.1360253159457727e-17,
         2.7051689770935186e-09),
        (851, -0.16386989650900033, -0.008751132514050724,
         5.069501833257329e-10),
        (1498, 0.0, 3.745962986629684e-15,
         7.244842408999643e-09),
        (1499, -2.580717267339441e-32, -2.9801922278209696e-17,
         1.94703889541136e-06),
    )),
}



@pytest.mark.slow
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
    status = v.status
    counts, check, _ = summary(v)
    want_counts, want_check, sample = FROZEN[name]
    assert counts == want_counts
    assert check == want_check
    if name.startswith("spatial-planar"):  # planar grasps in space: nothing resists their z
        assert not np.any(v.stable)        # translation (checked here, not computed again)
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


@pytest.mark.slow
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
