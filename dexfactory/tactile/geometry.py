"""An object's parts for the tactile renderer: the kernel's padded layout, grouped by kind.

The renderer asks the geometry kernel (:func:`dexfactory.scene.geometry.line_interval`) where
each taxel's line enters each part. That function is traced once per part kind, so the parts
are grouped by kind: one :class:`KindGroup` per ``KIND_CODES`` name, each the rows of that
kind from :func:`~dexfactory.scene.geometry.pad_parts` (part pose, padded size, part-frame hull
planes, already multiplied by the object scale) plus a validity mask. Nothing here is per
kind: a new kind in the kernel gets its group here by itself.

Parts come from ``dexfactory.scene.objects.Part`` (or anything with the same fields: kind,
size, pos, quat, vertices), or from :class:`Primitive`, the same layout for tests and quick
experiments.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple, Sequence

import numpy as np
from scipy.spatial import QhullError

from dexfactory.errors import AssetError
from dexfactory.scene.frames import quat_to_mat
from dexfactory.scene.geometry import (KIND_CODES, MAX_HULL_VERTICES, PAD_PLANE, GridLines, hull_planes,
                                       line_interval, pad_parts)

#: Key of the plane count in :func:`group_counts` / ``min_counts`` (the others are kinds).
PLANES = "planes"


@dataclass(frozen=True, eq=False)
class Primitive:
    """One convex piece in the object frame, unscaled (same fields as ``scene.objects.Part``)."""

    kind: str
    size: np.ndarray = field(default_factory=lambda: np.zeros(3))
    pos: np.ndarray = field(default_factory=lambda: np.zeros(3))
    quat: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0, 0.0]))
    vertices: np.ndarray | None = None


class KindGroup(NamedTuple):
    """The parts of one kind, padded to N rows (a leading per-world axis when batched)."""

    pos: np.ndarray  # (N, 3) part origin, object frame
    quat: np.ndarray  # (N, 4) wxyz, part -> object
    size: np.ndarray  # (N, 3) pad_parts sizes
    planes: np.ndarray  # (N, F, 4) part-frame hull planes (meshes), PAD_PLANE elsewhere
    valid: np.ndarray  # (N,) bool


class PartsByKind(NamedTuple):
    """One object's parts grouped by kernel kind (``{kind: KindGroup}``, ``KIND_CODES`` order).

    A JAX pytree; :func:`stack_object_arrays` gives every array a leading world axis.
    """

    groups: dict

    @property
    def batched(self) -> bool:
        """True when the arrays carry a leading per-world axis."""
        return np.ndim(next(iter(self.groups.values())).valid) == 2


def _checked_part(part, where: str) -> Primitive:
    """The part's fields as a :class:`Primitive` (unit quaternion), or a clear error."""
    kind = str(part.kind)
    if kind not in KIND_CODES:
        raise AssetError(f"{where}: unknown part kind {kind!r}; the geometry kernel knows "
                         f"{', '.join(KIND_CODES)} (turn other shapes into convex meshes)")
    quat = np.asarray(getattr(part, "quat", (1.0, 0.0, 0.0, 0.0)), dtype=np.float64).reshape(4)
    vertices = getattr(part, "vertices", None)
    if kind == "mesh":
        vertices = None if vertices is None else np.asarray(vertices, dtype=np.float64)
        if vertices is None or vertices.ndim != 2 or vertices.shape[1] != 3 or len(vertices) < 4:
            raise AssetError(f"{where}: a mesh part needs vertices (V>=4, 3) in the part frame, got "
                             f"{None if vertices is None else vertices.shape}")
        if len(vertices) > MAX_HULL_VERTICES:
            raise AssetError(f"{where}: {len(vertices)} vertices, more than the kernel's {MAX_HULL_VERTICES}; "
                             "simplify the hull")
        try:
            hull_planes(vertices)
        except QhullError as exc:
            raise AssetError(
                f"{where}: vertices do not span a 3-D convex hull (flat or degenerate mesh); "
                "give the part some thickness or use a box"
            ) from exc
    return Primitive(kind, np.atleast_1d(np.asarray(part.size, dtype=np.float64))[:3],
                     np.asarray(getattr(part, "pos", np.zeros(3)), dtype=np.float64).reshape(3),
                     quat / np.linalg.norm(quat), vertices)


def object_arrays(obj, scale: float = 1.0, *, min_counts: dict[str, int] | None = None) -> PartsByKind:
    """Convert an object (``ObjectAsset``, or a sequence of parts) into :class:`PartsByKind`.

    ``scale`` multiplies every length (part positions, sizes, vertices) as the object scale
    randomisation does. ``min_counts`` pads groups (``{"sphere": 2, "mesh": 3, "planes": 40}``)
    so objects of a batch share shapes; :func:`stack_object_arrays` does this for you.

    Args:
      obj: an ``ObjectAsset`` or a sequence of parts (``Part`` or :class:`Primitive`).
      scale: uniform object scale.
      min_counts: least rows per kind, and least planes per part (``"planes"``).

    Returns:
      The :class:`PartsByKind` of one object.

    Raises:
      AssetError: an unknown kind, a mesh without vertices or with a flat hull, no parts.
    """
    name = getattr(obj, "id", "object")
    scale = float(scale)
    if not scale > 0:
        raise AssetError(f"{name}: object scale must be positive, got {scale}")
    parts = [_checked_part(p, f"{name} part {i} ({p.kind})") for i, p in enumerate(getattr(obj, "parts", obj))]
    if not parts:
        raise AssetError(f"{name}: the object has no parts to render")
    counts = dict(min_counts or {})
    layout = pad_parts(parts, scale, name=name)
    n_planes = max(layout["planes"].shape[1], counts.get(PLANES, 0))
    groups = {}
    for kind, code in KIND_CODES.items():
        rows = np.flatnonzero(layout["kind"] == code)
        n = max(len(rows), counts.get(kind, 0))
        planes = np.tile(np.asarray(PAD_PLANE, np.float32), (n, n_planes, 1))
        planes[: len(rows), : layout["planes"].shape[1]] = layout["planes"][rows]
        group = KindGroup(
            pos=np.zeros((n, 3), np.float32),
            quat=np.tile(np.array([1, 0, 0, 0], np.float32), (n, 1)),
            size=np.ones((n, 3), np.float32),  # padding rows: finite 1/size
            planes=planes,
            valid=np.arange(n) < len(rows),
        )
        group.pos[: len(rows)] = layout["pos"][rows]
        group.quat[: len(rows)] = layout["quat"][rows]
        group.size[: len(rows)] = layout["size"][rows]
        groups[kind] = group
    return PartsByKind(groups)


def group_counts(arrays: PartsByKind) -> dict[str, int]:
    """Rows per kind and the plane count: the shapes ``min_counts`` pads to.

    Args:
      arrays: one object's arrays.

    Returns:
      dict ``{kind: rows, ..., "planes": F}``.
    """
    counts = {kind: len(g.valid) for kind, g in arrays.groups.items()}
    counts[PLANES] = next(iter(arrays.groups.values())).planes.shape[1]
    return counts


def stack_object_arrays(objects: Sequence, scales: Sequence[float] | None = None) -> PartsByKind:
    """One :class:`PartsByKind` with a leading world axis from several objects/scales.

    Use it when the worlds of a batch hold different objects or object scales (scale
    randomisation); groups are padded to the largest count of the batch.

    Args:
      objects: B objects (or part sequences).
      scales: B scales (default 1).

    Returns:
      :class:`PartsByKind` with a leading (B,) axis.
    """
    scales = [1.0] * len(objects) if scales is None else list(scales)
    if len(scales) != len(objects):
        raise AssetError(f"stack_object_arrays: {len(objects)} objects but {len(scales)} scales")
    singles = [object_arrays(o, s) for o, s in zip(objects, scales)]
    counts = {k: max(group_counts(a)[k] for a in singles) for k in group_counts(singles[0])}
    padded = [object_arrays(o, s, min_counts=counts) for o, s in zip(objects, scales)]
    return PartsByKind({kind: KindGroup(*(np.stack(v) for v in zip(*(p.groups[kind] for p in padded))))
                        for kind in padded[0].groups})


def entry_distance(arrays: PartsByKind, origins, direction) -> np.ndarray:
    """Line parameter where lines ``origins + t direction`` (object frame) enter the object.

    The kernel's :func:`~dexfactory.scene.geometry.line_interval` in numpy float64, the first
    entry over the valid parts.

    Args:
      arrays: one object's :class:`PartsByKind`.
      origins: (N, 3) line origins, object frame.
      direction: (3,) unit direction.

    Returns:
      (N,) entry parameters (may be negative), +inf where a line misses every part.
    """
    if arrays.batched:
        raise ValueError("entry_distance takes the arrays of one object, not a batch")
    o = np.atleast_2d(np.asarray(origins, float))
    u = np.asarray(direction, float)
    first = np.full(len(o), np.inf)
    zero = np.zeros((1, 1))
    for kind, g in arrays.groups.items():
        for i in np.flatnonzero(g.valid):
            rot = quat_to_mat(np.asarray(g.quat[i], float))  # part -> object
            o_part = (o - np.asarray(g.pos[i], float)) @ rot
            lines = GridLines(o_part, np.zeros_like(o_part), np.zeros_like(o_part), np.broadcast_to(u @ rot, o.shape),
                              zero, zero)
            lo, hi = line_interval(kind, np.asarray(g.size[i], float), np.asarray(g.planes[i], float), lines)
            lo, hi = lo[:, 0, 0], hi[:, 0, 0]
            first = np.where(lo <= hi, np.minimum(first, lo), first)
    return first
