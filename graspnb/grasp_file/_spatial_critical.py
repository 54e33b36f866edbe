"""``--critical contact.N.FIELD`` on a spatial file: the family of its grasp, as batches.

The search is the planar one (:func:`graspnb.grasp_file.critical`,
:func:`graspnb.model.search.search`); only the family differs: variants of the file's
:class:`~graspnb.model.spatial.SpatialGraspArray` with one field of one contact changed,
judged by :func:`~graspnb.model.spatial_stability.assess_spatial`.
"""

from __future__ import annotations

import difflib
import math
import re

import numpy as np

from ..model.spatial import SpatialGraspArray, inside_model_array
from ..model.stability import assess_many
from ._critical import MAX_OFFSET, _Family, _length
from ._read import GraspFileError
from ._spatial import SpatialGraspFile, why_outside

#: Fields of ``--critical contact.N.FIELD`` for a spatial file. ``finger_radius`` sets both
#: of the tip's radii (a sphere), ``finger_radii.1`` the first alone (its direction kept);
#: the object's likewise.
SPATIAL_CRITICAL_FIELDS = ("finger_radius", "finger_radii.1", "finger_radii.2",
                           "object_radius", "object_radii.1", "object_radii.2", "stiffness",
                           "offset")


def spatial_parameter(grasp_file: SpatialGraspFile, text: str):
    """``(index from 0, field)`` of ``contact.N.FIELD``; a clear error otherwise."""
    match = re.fullmatch(r"contact\.([0-9]+)\.([a-z_]+(?:\.[0-9]+)?)", text or "",
                         flags=re.ASCII)
    if not match:
        raise GraspFileError(grasp_file.path, f"must be contact.N.FIELD with N from 1 (digits "
                             f"0-9) and FIELD one of {', '.join(SPATIAL_CRITICAL_FIELDS)}, got "
                             f"{text!r}", field="--critical")
    number, field = int(match.group(1)), match.group(2)
    n = grasp_file.n_contacts
    if not 1 <= number <= n:
        raise GraspFileError(grasp_file.path, f"contact {number} does not exist (the file has "
                             f"{n} contacts, numbered 1 to {n})", field=f"--critical {text}")
    if field == "preload":
        raise GraspFileError(
            grasp_file.path, "changing this preload alone unbalances the grasp: the other "
            "contacts stay as they are, so the grasp has no equilibrium to be stable about; "
            "change the preloads together in the file", number, "preload")
    if field not in SPATIAL_CRITICAL_FIELDS:
        close = difflib.get_close_matches(field, SPATIAL_CRITICAL_FIELDS, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise GraspFileError(grasp_file.path, f"unknown field of a spatial contact{hint}; one "
                             f"of {', '.join(SPATIAL_CRITICAL_FIELDS)}",
                             field=f"--critical {text}")
    return number - 1, field


class SpatialFamily(_Family):
    """The file's spatial grasp with one field of one contact set to many values."""

    def __init__(self, grasp_file: SpatialGraspFile, index: int, field: str):
        self.file, self.index, self.field = grasp_file, index, field
        self.base = grasp_file.grasps
        geometry = self.base.local_geometry()
        self.local = [np.asarray(g[0, index]) for g in geometry]

    @property
    def _radius(self) -> bool:
        return self.field.startswith(("finger_radi", "object_radi"))

    def _radii(self, x):
        """Finger and object radii of the contact for values ``x``, shape (m, 2) each."""
        fr, _, ob, _ = self.local
        rho = np.where(x == -np.inf, np.inf, x)  # both infinities are a flat surface
        rho = np.where(np.isnan(rho), 1.0, rho)
        finger, obj = np.tile(fr, (x.size, 1)), np.tile(ob, (x.size, 1))
        target = finger if self.field.startswith("finger") else obj
        if self.field.endswith("_radius"):
            target[:] = rho[:, None]
        else:
            target[:, int(self.field[-1]) - 1] = rho
        return finger, obj

    def valid(self, x) -> np.ndarray:
        if self._radius:
            finger, obj = self._radii(x)
            _, fa, _, oa = self.local
            return inside_model_array(finger, fa, obj, oa) & ~np.isnan(x)
        if self.field == "stiffness":
            return x >= 0
        return np.abs(x) <= MAX_OFFSET

    def why_excluded(self, x: float) -> str:
        if not self._radius:
            return super().why_excluded(x)
        finger, obj = self._radii(np.array([x]))
        _, fa, _, oa = self.local
        return why_outside(finger[0], fa, obj[0], oa)

    def special(self) -> tuple:
        """A sharp and a flat radius, and where a direction's relative curvature is 0."""
        if not self._radius:
            return (0.0, math.inf)
        fr, _, ob, _ = self.local
        other = ob if self.field.startswith("finger") else fr
        return (0.0, math.inf, -math.inf) + tuple(
            -float(r) for r in set(other.tolist()) if math.isfinite(r) and r != 0)

    def scale(self) -> float:
        if self.field == "stiffness":
            k = self.base.stiffness[0]
            finite = k[np.isfinite(k) & (k > 0)]
            if finite.size:
                return float(np.median(finite))
            return max(float(self.base.preload.sum()) / _length(self.file), 1e-300)
        return _length(self.file)

    def _verdicts(self, values):
        m, j, b = values.size, self.index, self.base
        fields = {name: np.repeat(getattr(b, name), m, axis=0) for name in (
            "position", "direction", "finger_radii", "object_radii", "stiffness", "preload",
            "finger_axis", "object_axis")}
        if self._radius:
            fields["finger_radii"][:, j], fields["object_radii"][:, j] = self._radii(values)
        elif self.field == "stiffness":
            fields["stiffness"][:, j] = values
        else:  # offset along the normal: the preload stays on its line
            fields["position"][:, j] = b.position[0, j] + values[:, None] * b.direction[0, j]
        batch = SpatialGraspArray(**fields, equilibrium_tolerance=b.equilibrium_tolerance)
        return assess_many(batch, spectrum=False)

