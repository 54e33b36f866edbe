"""graspnb: the Howard–Kumar grasp stability model of the paper, tested and reusable.

Start with :class:`Contact` and :class:`Grasp` for your own grasp, and
:func:`assess_stability`; for many grasps at once, :class:`GraspArray` and
:func:`assess_many`. :mod:`graspnb.studies.paper` holds the paper's example.
"""

from .model.contact import local_stiffness, local_stiffness_symbolic
from .model.families import critical_distance
from .model.grasp import Contact, Grasp, GraspArray
from .model.search import StableSet, Threshold
from .model.stability import (
    ReducedStiffness,
    Stability,
    StabilityArray,
    assess_many,
    assess_stability,
    is_stable,
    reduced_stiffness,
)

__all__ = [
    "Contact",
    "Grasp",
    "GraspArray",
    "ReducedStiffness",
    "Stability",
    "StabilityArray",
    "StableSet",
    "Threshold",
    "assess_many",
    "assess_stability",
    "critical_distance",
    "is_stable",
    "local_stiffness",
    "local_stiffness_symbolic",
    "reduced_stiffness",
]
__version__ = "0.1.0"
