r"""Grasp files: a planar or spatial grasp written in TOML, for ``python -m graspnb analyze``.

A grasp file has one ``[[contact]]`` table per contact, in mm, N and N/mm::

    name = "Fig. 1, case ffp, r = 50 mm"     # optional
    equilibrium_tolerance = 1e-6             # optional (this is the default)

    [[contact]]
    point = [-25.980762, -15.0]   # where the finger touches the object, in frame O [mm]
    normal = [0.866025, 0.5]      # direction of the finger's force on the object
    finger_radius = inf           # 0 = pointed tip, inf = flat finger, < 0 concave [mm]
    object_radius = 0.0           # 0 = a vertex of the object, inf = a flat face, < 0 concave
    stiffness = 30.0              # normal stiffness [N/mm], inf = rigid
    preload = 3.0                 # initial contact force [N]

Every field is required and no other is accepted, so that a typo is an error
and not a default. ``normal`` may have any length. A curvature is 1/radius. The
preloads must balance: the net force and moment of the contact forces vanish (three
contacts balance only when their lines of action meet in one point);
:func:`balance` (``python -m graspnb balance FILE``) finds preloads that do.

Three optional fields make a contact stick and roll without slipping
(:mod:`graspnb.model.friction`): ``friction = "stick"``, ``tangential_stiffness`` [N/mm]
(required with it; ``inf`` is rigid) and ``rotational_stiffness`` [N mm/rad]
(default ``inf``: a tip that does not turn). Without them a contact is frictionless.

A file whose points have three components is spatial: the same reader, report,
``--critical`` and ``balance`` (one radius or two principal radii with a direction per
surface; the verdict in six degrees of freedom)::

    [[contact]]
    point = [0.0, 0.0, 25.0]          # [mm], frame O
    normal = [0.0, 0.0, -1.0]         # direction of the finger's force on the object
    finger_radius = 5.0               # one number: 0 pointed, inf flat, else a sphere [mm]
    object_radii = [20.0, 31.25]      # the object's principal radii there [mm]
    object_direction = [1.0, 0.0, 0.0]  # unit tangent along the first radius's axis
    stiffness = 30.0                  # [N/mm], inf rigid
    preload = 3.0                     # [N]

Either surface is one number (``finger_radius``, ``object_radius``: the same in every
direction) or two (``finger_radii``, ``object_radii``) with the direction of the first
(``finger_direction``, ``object_direction``; needed only when the two differ).

An optional ``[outline]`` table gives the object's exact shape
(:mod:`graspnb.model.outlines`; fields in ``OUTLINE_FIELDS``): a ``polygon``, ``circle``,
``ellipse``, ``rounded_polygon`` or ``superellipse`` in the plane, an ``ellipsoid``,
``sphere``, ``cylinder`` or ``box`` in space. Every contact's point, normal and object
radius (radii and direction) must then agree with it to the file's
``geometry_tolerance`` (default ``GEOMETRY_TOLERANCE``, relative: numbers typed with six
or seven digits meet it), and a contact may give its place instead (``PLACEMENT_FIELDS``):
``at``, the direction from the outline's centre in degrees (a polar angle, or
``[azimuth, elevation]`` in space), or a polygon's ``vertex``; its point, inward normal
and object radius are then filled in exactly (a vertex or an edge has no normal: the
contact gives it, within the faces' normals)::

    [outline]
    ellipse = {centre = [0.0, 0.0], axes = [40.0, 25.0], angle = 0.0}
    # or: polygon = {vertices = [[-30.0, -15.0], [30.0, -15.0], [0.0, 52.0]]}
    # or, in space: ellipsoid = {semi_axes = [40.0, 30.0, 20.0]}

    [[contact]]
    at = 270.0                # the bottom of the ellipse: point, normal, radius 64 mm
    finger_radius = 0.0
    stiffness = 30.0
    preload = 3.0

A spatial file may give an ellipsoid as the older ``[ellipsoid]`` table (``semi_axes``,
optional ``axes`` rows and ``centre``) instead. ``analyze --simulate`` in space needs the
outline of an ellipsoid or a sphere (MuJoCo needs the whole object).

Numbers typed by hand carry 6 or 7 digits (0.866025 for :math:`\sqrt{3}/2`), so a
file's preloads balance only to about :math:`10^{-7}` of the total preload. The
:class:`~graspnb.model.grasp.Grasp` default (:math:`10^{-9}`) would refuse such a file;
files use ``DEFAULT_EQUILIBRIUM_TOLERANCE`` (relative, :math:`10^{-6}`) instead,
which a file can change with a top-level ``equilibrium_tolerance`` and the
command line with ``--equilibrium-tolerance``.

The jobs live in one module each, each for both dimensions: reading and checking
(``_read``; every problem is a :class:`GraspFileError` whose message is one line naming
the file, the contact and the field), the report (``_report``: :func:`analyze` as a
dictionary, the JSON of the command, and :func:`format_report`), the stable set over one
field (``_critical``: :func:`critical`), balancing preloads (``_balance``), and the
dynamic check and the drawing (``_outputs``: :func:`simulate`, :func:`plot`).
"""

from ._balance import balance, corrected_text
from ._critical import (
    CRITICAL_FIELDS,
    SPATIAL_CRITICAL_FIELDS,
    UNITS,
    CriticalNotFound,
    critical,
    default_bracket,
    estimate_seconds,
)
from ._design import design, parse_tips, read_outline_file
from ._errors import GraspFileError
from ._outline import OUTLINE_FIELDS
from ._outputs import PLOT_SUFFIXES, plot, simulate
from ._read import (
    DEFAULT_EQUILIBRIUM_TOLERANCE,
    FIELDS,
    FRICTION_FIELDS,
    GEOMETRY_TOLERANCE,
    MAX_CONTACTS,
    PLACEMENT_FIELDS,
    SPATIAL_FIELDS,
    TOP_LEVEL,
    GraspFile,
    parse_grasp,
    read_grasp_file,
)
from ._report import analyze, format_critical, format_report
from ._tolerance import DEFAULT_SAMPLES, TOLERANCE_FIELDS, parse_tolerances, tolerance

__all__ = [
    "CRITICAL_FIELDS", "DEFAULT_EQUILIBRIUM_TOLERANCE", "DEFAULT_SAMPLES", "FIELDS",
    "FRICTION_FIELDS",
    "GEOMETRY_TOLERANCE", "MAX_CONTACTS", "OUTLINE_FIELDS", "PLACEMENT_FIELDS",
    "PLOT_SUFFIXES", "SPATIAL_CRITICAL_FIELDS", "SPATIAL_FIELDS", "TOLERANCE_FIELDS",
    "TOP_LEVEL", "UNITS",
    "CriticalNotFound", "GraspFile", "GraspFileError",
    "analyze", "balance", "corrected_text", "critical", "default_bracket", "design",
    "estimate_seconds", "parse_tips", "read_outline_file",
    "format_critical", "format_report", "parse_grasp", "parse_tolerances", "plot",
    "read_grasp_file", "simulate", "tolerance",
]

# Each object is documented, and referred to, where users import it from: here.
for _name in __all__:
    _obj = globals()[_name]
    if callable(_obj) and getattr(_obj, "__module__", "").startswith(__name__ + "._"):
        _obj.__module__ = __name__
del _name, _obj
