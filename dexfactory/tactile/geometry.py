"""Object geometry as fixed-shape arrays for the tactile renderer: the kernel's parts, grouped by kind.

The renderer intersects taxel lines with each part (a line interval per kind, not a distance),
so it wants the parts grouped by kind, each group a padded array with a validity mask, traced
once by JAX. The parts and their mesh hull planes are the geometry kernel's
(:mod:`dexfactory.scene.geometry`); this module only regroups them.

- ``ellip``: spheres and ellipsoids, part pose + radii (3,) (a sphere has equal radii);
- ``box``: part pose + half-extents (3,);
- ``caps``: part pose + (radius, half-length) about the part z axis (MuJoCo convention);
- ``mesh``: convex pieces as half-spaces ``n . p <= d`` in the **object** frame, (M, F, 4),
  padded with the always-true plane ``0 . p <= 1``.

Everything is already multiplied by the object scale. Parts come from
``dexfactory.scene.objects.Part`` (or anything with the same fields: kind, size, pos, quat,
vertices), or from :class:`Primitive`, the same layout for tests and quick experiments.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, NamedTuple, Sequence

import numpy as np

from scipy.spatial import QhullError

from dexfactory.errors import AssetError
from dexfactory.scene.frames import quat_to_mat  # noqa: F401  (re-exported for the tactile modules)
from dexfactory.scene.geometry import hull_planes, transform_planes

#: Plane that every point satisfies (0 . p <= 1): pads mesh groups to a common face count.
PAD_PLANE = np.array([0.0, 0.0, 0.0, 1.0])


@dataclass(frozen=True, eq=False)
class Primitive:
    """One convex piece in the object frame, unscaled (same fields as ``scene.objects.Part``)."""

    kind: str
    size: np.ndarray = field(default_factory=lambda: np.zeros(3))
    pos: np.ndarray = field(default_factory=lambda: np.zeros(3))
    quat: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0, 0.0]))
    vertices: np.ndarray | None = None


class ObjectArrays(NamedTuple):
    """Padded per-kind arrays of one object (or a batch of objects with a leading axis)."""

    ellip_pos: np.ndarray  # (Ne, 3) part centre, object frame
    ellip_quat: np.ndarray  # (Ne, 4) wxyz
    ellip_radii: np.ndarray  # (Ne, 3)
    ellip_valid: np.ndarray  # (Ne,) bool
    box_pos: np.ndarray  # (Nb, 3)
    box_quat: np.ndarray  # (Nb, 4)
    box_half: np.ndarray  # (Nb, 3)
    box_valid: np.ndarray  # (Nb,)
    caps_pos: np.ndarray  # (Nc, 3)
    caps_quat: np.ndarray  # (Nc, 4)
    caps_size: np.ndarray  # (Nc, 2) radius, half-length
    caps_valid: np.ndarray  # (Nc,)
    mesh_planes: np.ndarray  # (Nm, F, 4) n (3), d: inside where n . p <= d, object frame
    mesh_valid: np.ndarray  # (Nm,)

    @property
    def batched(self) -> bool:
        """True when the arrays carry a leading per-world axis."""
        return np.ndim(self.ellip_valid) == 2


def _mesh_planes(vertices: np.ndarray, pos: np.ndarray, quat: np.ndarray, scale: float, where: str) -> np.ndarray:
    """Object-frame half-spaces (F, 4) ``n . p <= d`` of a scaled mesh part: the kernel's hull
    planes (:func:`dexfactory.scene.geometry.hull_planes`) moved out of the part frame."""
    vertices = np.asarray(vertices, dtype=np.float64)
    if vertices.ndim != 2 or vertices.shape[1] != 3 or len(vertices) < 4:
        raise AssetError(f"{where}: vertices must be a (V>=4, 3) array, got shape {vertices.shape}")
    try:
        planes = hull_planes(vertices)
    except QhullError as exc:
        raise AssetError(
            f"{where}: vertices do not span a 3-D convex hull (flat or degenerate mesh); "
            "give the part some thickness or use a box"
        ) from exc
    return transform_planes(planes, pos, quat, scale)


def _part_fields(part) -> tuple[str, np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    kind = str(part.kind)
    size = np.atleast_1d(np.asarray(part.size, dtype=np.float64))
    pos = np.asarray(getattr(part, "pos", np.zeros(3)), dtype=np.float64).reshape(3)
    quat = np.asarray(getattr(part, "quat", (1.0, 0.0, 0.0, 0.0)), dtype=np.float64).reshape(4)
    vertices = getattr(part, "vertices", None)
    return kind, size, pos, quat, None if vertices is None else np.asarray(vertices, dtype=np.float64)


def object_arrays(obj, scale: float = 1.0, *, min_counts: dict[str, int] | None = None) -> ObjectArrays:
    """Convert an object (``ObjectAsset``, or a sequence of parts) into :class:`ObjectArrays`.

    ``scale`` multiplies every length (part positions, sizes, vertices) as the object scale
    randomisation does. ``min_counts`` pads groups (``{"ellip": 2, "mesh": 3, "faces": 40}``)
    so objects of a batch share shapes; :func:`stack_object_arrays` does this for you.

    Args:
      obj: an ``ObjectAsset`` or a sequence of parts (``Part`` or :class:`Primitive`).
      scale: uniform object scale.
      min_counts: least rows per group and least faces.

    Returns:
      The :class:`ObjectArrays` of one object.

    Raises:
      AssetError: an unknown kind, a mesh without vertices or with a flat hull, no parts.
    """
    parts: Iterable = getattr(obj, "parts", obj)
    name = getattr(obj, "id", "object")
    scale = float(scale)
    if not scale > 0:
        raise AssetError(f"{name}: object scale must be positive, got {scale}")
    groups: dict[str, list] = {"ellip": [], "box": [], "caps": [], "mesh": []}
    for index, part in enumerate(parts):
        kind, size, pos, quat, vertices = _part_fields(part)
        where = f"{name} part {index} ({kind})"
        unscaled_pos, pos = pos, pos * scale
        if kind == "sphere":
            groups["ellip"].append((pos, quat, np.full(3, size[0] * scale)))
        elif kind == "ellipsoid":
            groups["ellip"].append((pos, quat, size[:3] * scale))
        elif kind == "box":
            groups["box"].append((pos, quat, size[:3] * scale))
        elif kind == "capsule":
            groups["caps"].append((pos, quat, size[:2] * scale))
        elif kind == "mesh":
            if vertices is None:
                raise AssetError(f"{where}: a mesh part needs vertices (V, 3) in the part frame")
            groups["mesh"].append(_mesh_planes(vertices, unscaled_pos, quat, scale, where))
        else:
            raise AssetError(
                f"{where}: unknown part kind {kind!r}; the tactile renderer supports "
                "sphere, ellipsoid, box, capsule and mesh (convex pieces)"
            )
    if not any(groups.values()):
        raise AssetError(f"{name}: the object has no parts to render")
    counts = dict(min_counts or {})

    def pose_group(key: str, width: int):
        rows = groups[key]
        n = max(len(rows), counts.get(key, 0))
        pos = np.zeros((n, 3), np.float32)
        quat = np.tile(np.array([1, 0, 0, 0], np.float32), (n, 1))
        size = np.ones((n, width), np.float32)
        valid = np.zeros(n, bool)
        for i, (p, q, s) in enumerate(rows):
            pos[i], quat[i], size[i], valid[i] = p, q / np.linalg.norm(q), s, True
        return pos, quat, size, valid

    n_mesh = max(len(groups["mesh"]), counts.get("mesh", 0))
    n_faces = max([len(p) for p in groups["mesh"]] + [counts.get("faces", 0), 1])
    planes = np.tile(PAD_PLANE.astype(np.float32), (n_mesh, n_faces, 1))
    mesh_valid = np.zeros(n_mesh, bool)
    for i, part_planes in enumerate(groups["mesh"]):
        planes[i, : len(part_planes)] = part_planes
        mesh_valid[i] = True
    return ObjectArrays(
        *pose_group("ellip", 3), *pose_group("box", 3), *pose_group("caps", 2), planes, mesh_valid
    )


def group_counts(arrays: ObjectArrays) -> dict[str, int]:
    """Part counts per group and the face count: the shapes ``min_counts`` pads to.

    Args:
      arrays: one object's arrays.

    Returns:
      dict ``ellip``, ``box``, ``caps``, ``mesh``, ``faces`` -> count.
    """
    return {
        "ellip": len(arrays.ellip_valid),
        "box": len(arrays.box_valid),
        "caps": len(arrays.caps_valid),
        "mesh": arrays.mesh_planes.shape[0],
        "faces": arrays.mesh_planes.shape[1],
    }


def stack_object_arrays(objects: Sequence, scales: Sequence[float] | None = None) -> ObjectArrays:
    """One :class:`ObjectArrays` with a leading world axis from several objects/scales.

    Use it when the worlds of a batch hold different objects or object scales (scale
    randomisation); groups are padded to the largest count of the batch.

    Args:
      objects: B objects (or part sequences).
      scales: B scales (default 1).

    Returns:
      :class:`ObjectArrays` with a leading (B,) axis.
    """
    scales = [1.0] * len(objects) if scales is None else list(scales)
    if len(scales) != len(objects):
        raise AssetError(f"stack_object_arrays: {len(objects)} objects but {len(scales)} scales")
    singles = [object_arrays(o, s) for o, s in zip(objects, scales)]
    counts = {k: max(group_counts(a)[k] for a in singles) for k in group_counts(singles[0])}
    padded = [object_arrays(o, s, min_counts=counts) for o, s in zip(objects, scales)]
    return ObjectArrays(*(np.stack(field_values) for field_values in zip(*padded)))


_group_counts = group_counts  # earlier private name, still imported by synth.pipeline
