"""The object-geometry kernel: convex part kinds, hull planes, signed distance and the padded layout.

Every stage that asks "how far is this point from the object" comes here: ``scene.objects``
(:meth:`Part.signed_distance`, surface checks), stage 1 (``synth.align``, the JAX twin under
``jax.grad``), stage 2 (``synth.refine``, through ``ObjectAsset.signed_distance``), the template
checks (``synth.templates``, MuJoCo collider primitives) and the tactile renderer (its layout
from :func:`pad_parts`, its depth from :func:`line_interval`: where the pad-normal lines enter
the object, the same surface as the distance's zero set).

Part kinds (``KIND_CODES``): ``sphere`` size ``(r,)``, ``box`` half-extents ``(hx, hy, hz)``,
``capsule`` ``(r, half_length)`` about the part z axis, ``mesh`` a convex hull given by its
face planes. To add a kind: give it a code in ``KIND_CODES``, a branch in
:func:`local_signed_distance` and in :func:`part_sdf_jax` (``tests/test_geometry.py`` checks the
two agree), its size in :func:`pad_parts`, its line interval in ``_LINE_INTERVALS`` (the
tactile maps; the same test checks it against the distance); then the per-kind facts of
``scene.objects.Part`` (volume, area, surface samples, trimesh, bounds, MuJoCo geom type).

Distance of a part-frame point x: sphere ``|x| - r``; box the usual box SDF; capsule
``|x - (0, 0, clip(x_z, -h, h))| - r``; mesh ``max_f (n_f . x - d_f)`` (exact inside and straight
out of a face, a lower bound outside near edges and corners: cheap, and smooth enough for
L-BFGS). An object's distance is the minimum over its parts.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.spatial import ConvexHull

from dexfactory.batching import to_device
from dexfactory.scene.frames import quat_to_mat

KIND_CODES = {"sphere": 0, "box": 1, "capsule": 2, "mesh": 3}
MAX_HULL_VERTICES = 64
#: Stand-in for an infinite line parameter (m); finite so that 0 * BIG stays 0.
BIG = 1.0e6
#: Below this |cos| a line counts as parallel to a plane / axis.
PARALLEL_EPS = 1.0e-9
#: Padding plane (n . x - d with n = 0, d = 1e9): never the max of a mesh distance.
PAD_PLANE = (0.0, 0.0, 0.0, 1e9)


# ---------------------------------------------------------------------------------------------
# Convex hulls
# ---------------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=4096)
def _hull_cached(key: bytes, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
    verts = np.frombuffer(key, dtype=float).reshape(n, 3)
    hull = ConvexHull(verts)
    eq = hull.equations  # (T, 4): n . x + offset <= 0 inside, n outward unit
    planes = np.column_stack([eq[:, :3], -eq[:, 3]])  # n . x - d <= 0 inside
    # qhull triangulates facets; coplanar triangles give the same plane, keep one of each.
    _, keep = np.unique(np.round(planes, 9), axis=0, return_index=True)
    planes = planes[np.sort(keep)]
    tris, normals = verts[hull.simplices], eq[:, :3].copy()
    for arr in (planes, tris, normals):  # cached and shared: keep callers from editing them
        arr.flags.writeable = False
    return planes, tris, normals, float(hull.area), float(hull.volume)


def hull_data(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
    """Face planes, triangles, normals, area and volume of the convex hull of a vertex set.

    The one hull routine of the package (cached by vertex bytes; results are read-only).

    Args:
      vertices: (V, 3) points, V >= 4, spanning a volume.

    Returns:
      ``(planes, triangles, normals, area, volume)``: planes (F, 4) ``(nx, ny, nz, d)`` with
      unit outward n, inside where ``n . x - d <= 0``, coplanar triangles merged into one plane;
      triangles (T, 3, 3); outward unit triangle normals (T, 3); area (m^2); volume (m^3).

    Raises:
      scipy.spatial.QhullError: the points are flat or too few.
    """
    v = np.ascontiguousarray(vertices, dtype=float)
    return _hull_cached(v.tobytes(), v.shape[0])


def hull_planes(vertices: np.ndarray) -> np.ndarray:
    """Face planes (F, 4) of the convex hull of ``vertices`` (see :func:`hull_data`).

    Args:
      vertices: (V, 3) points spanning a volume.

    Returns:
      (F, 4) read-only planes ``(nx, ny, nz, d)``, inside where ``n . x - d <= 0``.
    """
    return hull_data(vertices)[0]


# ---------------------------------------------------------------------------------------------
# Signed distance (numpy)
# ---------------------------------------------------------------------------------------------


def local_signed_distance(kind: str, size, p, planes=None, xp=np):
    """Signed distance (> 0 outside) of points given in a part's own frame.

    Args:
      kind: ``sphere``, ``box``, ``capsule`` or ``mesh``.
      size: the kind's size (MuJoCo convention; trailing entries ignored); unused for meshes.
      p: (..., 3) points in the part frame.
      planes: (F, 4) face planes of a mesh part (:func:`hull_planes`).
      xp: the array module, ``numpy`` or ``jax.numpy`` (the same formula traced).

    Returns:
      (...,) signed distances (m).

    Raises:
      ValueError: an unknown kind, or a mesh without planes.
    """
    p = np.asarray(p, dtype=float) if xp is np else xp.asarray(p)
    if kind == "sphere":
        return xp.linalg.norm(p, axis=-1) - size[0]
    if kind == "box":
        q = xp.abs(p) - xp.asarray(size[:3], dtype=p.dtype)
        outside = xp.linalg.norm(xp.maximum(q, 0.0), axis=-1)
        return outside + xp.minimum(q.max(axis=-1), 0.0)
    if kind == "capsule":
        r, h = size[0], size[1]
        on_axis = xp.clip(p[..., 2], -h, h)
        return xp.linalg.norm(xp.stack([p[..., 0], p[..., 1], p[..., 2] - on_axis], -1), axis=-1) - r
    if kind == "mesh":
        if planes is None:
            raise ValueError("a mesh part's distance needs its face planes")
        return (p @ planes[:, :3].T - planes[:, 3]).max(axis=-1)
    raise ValueError(f"unknown part kind {kind!r}; known: {', '.join(KIND_CODES)}")


# ---------------------------------------------------------------------------------------------
# The padded layout
# ---------------------------------------------------------------------------------------------


def pad_parts(parts: Sequence, scale: float = 1.0, max_parts: int | None = None,
              max_planes: int | None = None, name: str = "object") -> dict[str, np.ndarray]:
    """Fixed-shape arrays of an object's scaled parts: the one padded layout of the package.

    Args:
      parts: ``scene.objects.Part``-like items (``kind``, ``size``, ``pos``, ``quat``, ``vertices``).
      scale: uniform object scale (positive).
      max_parts: P, pad to this many parts (default: the part count).
      max_planes: F, pad to this many planes (default: the largest plane count, at least 1).
      name: the object's name, for error messages.

    Returns:
      dict of arrays (V = 64):

      - ``kind`` (P,) int32: ``KIND_CODES``, -1 padding; ``valid`` (P,) bool
      - ``size`` (P, 3): sphere (r, 0, 0), box half-extents, capsule (r, half_length, 0), mesh 0
      - ``pos`` (P, 3), ``quat`` (P, 4) wxyz: part frame in the object frame (padding identity)
      - ``planes`` (P, F, 4): mesh face planes in the part frame (:func:`hull_planes`, d
        scaled); padding rows ``PAD_PLANE``
      - ``vertices`` (P, V, 3): mesh vertices in the part frame, padded by repeating the first
        (support-function safe); zeros for other kinds; ``n_vertices`` (P,) int32

    Raises:
      ValueError: more parts or planes than ``max_parts`` / ``max_planes``.
    """
    n_parts = len(parts)
    P = n_parts if max_parts is None else int(max_parts)
    if P < n_parts:
        raise ValueError(f"object '{name}' has {n_parts} parts, more than max_parts={P}")
    planes_list = [hull_planes(p.vertices) if p.kind == "mesh" else np.zeros((0, 4)) for p in parts]
    F_needed = max([len(pl) for pl in planes_list] + [1])
    F = F_needed if max_planes is None else int(max_planes)
    if F < F_needed:
        raise ValueError(f"object '{name}' has a part with {F_needed} planes, more than max_planes={F}")
    out = {
        "kind": np.full(P, -1, np.int32),
        "valid": np.zeros(P, bool),
        "size": np.zeros((P, 3)),
        "pos": np.zeros((P, 3)),
        "quat": np.tile([1.0, 0.0, 0.0, 0.0], (P, 1)),
        "planes": np.tile(PAD_PLANE, (P, F, 1)),
        "vertices": np.zeros((P, MAX_HULL_VERTICES, 3)),
        "n_vertices": np.zeros(P, np.int32),
    }
    for i, (part, planes) in enumerate(zip(parts, planes_list)):
        out["kind"][i] = KIND_CODES[part.kind]
        out["valid"][i] = True
        out["pos"][i] = part.pos * scale
        out["quat"][i] = part.quat
        if part.kind == "mesh":
            out["planes"][i, : len(planes), :3] = planes[:, :3]
            out["planes"][i, : len(planes), 3] = planes[:, 3] * scale
            v = part.vertices * scale
            out["vertices"][i] = v[0]
            out["vertices"][i, : len(v)] = v
            out["n_vertices"][i] = len(v)
        else:
            out["size"][i, : len(part.size)] = np.asarray(part.size) * scale
    return out


def padded_signed_distance(arrays: dict[str, np.ndarray], points: np.ndarray) -> np.ndarray:
    """Signed distance (N,) of object-frame points to an object in the :func:`pad_parts` layout.

    Args:
      arrays: one object's :func:`pad_parts` dict.
      points: (N, 3) object-frame points (same scale as the arrays).

    Returns:
      (N,) minimum over the valid parts of :func:`local_signed_distance`.
    """
    kinds = {code: kind for kind, code in KIND_CODES.items()}
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    out = []
    for i in np.flatnonzero(arrays["valid"]):
        local = (pts - arrays["pos"][i]) @ quat_to_mat(arrays["quat"][i])
        out.append(local_signed_distance(kinds[int(arrays["kind"][i])], arrays["size"][i], local, arrays["planes"][i]))
    return np.min(out, axis=0)


@dataclass(frozen=True)
class PaddedObjects:
    """:func:`pad_parts` of O objects at unit scale, padded to common P parts and F planes."""

    kind: np.ndarray      # (O, P) int32, -1 padding
    size: np.ndarray      # (O, P, 3)
    pos: np.ndarray       # (O, P, 3)
    quat: np.ndarray      # (O, P, 4)
    planes: np.ndarray    # (O, P, F, 4)
    extent: np.ndarray    # (O,) largest bounding-box edge, m (unit scale)
    centre: np.ndarray    # (O, 3) bounding-box centre, object frame (unit scale)

    @classmethod
    def from_objects(cls, objects: Sequence, max_parts: int | None = None,
                     max_planes: int | None = None) -> "PaddedObjects":
        """Stack ``ObjectAsset``s.

        Args:
          objects: ``scene.objects.ObjectAsset`` list.
          max_parts: P (default: the most parts of any object).
          max_planes: F (default: the most planes of any part).

        Returns:
          The stacked layout.
        """
        P = max_parts or max(len(o.parts) for o in objects)
        F = max_planes or max(o.parts_arrays(1.0)["planes"].shape[1] for o in objects)
        arrs = [o.parts_arrays(1.0, max_parts=P, max_planes=F) for o in objects]
        return cls(
            kind=np.stack([a["kind"] for a in arrs]),
            size=np.stack([a["size"] for a in arrs]),
            pos=np.stack([a["pos"] for a in arrs]),
            quat=np.stack([a["quat"] for a in arrs]),
            planes=np.stack([a["planes"] for a in arrs]),
            extent=np.array([o.extent(1.0) for o in objects]),
            centre=np.array([o.bounds(1.0).mean(axis=0) for o in objects]),
        )

    def jax_tree(self) -> dict:
        """The float32 device arrays :func:`object_sdf_jax` indexes (rotations computed once).

        Returns:
          dict ``kind`` (O, P), ``size`` (O, P, 3), ``pos`` (O, P, 3), ``R`` (O, P, 3, 3),
          ``planes`` (O, P, F, 4).
        """
        return {
            "kind": to_device(self.kind),
            "size": to_device(self.size, np.float32),
            "pos": to_device(self.pos, np.float32),
            "R": to_device(quat_to_mat(self.quat), np.float32),
            "planes": to_device(self.planes, np.float32),
        }


# ---------------------------------------------------------------------------------------------
# Signed distance (JAX twin)
# ---------------------------------------------------------------------------------------------


def safe_norm(v):
    """|v| with a finite gradient at v = 0 (``jnp.linalg.norm``'s is NaN there).

    Args:
      v: a JAX vector.

    Returns:
      scalar ``sqrt(v . v + 1e-18)``.
    """
    import jax.numpy as jnp

    return jnp.sqrt(jnp.sum(v * v) + 1e-18)


def part_sdf_jax(kind, size, pos, R, planes, x):
    """JAX twin of :func:`local_signed_distance` for one part, from an object-frame point.

    Args:
      kind: scalar int code (``KIND_CODES``; -1 padding gives 1e3).
      size: (3,) padded size; pos: (3,) part origin; R: (3, 3) part rotation (part -> object).
      planes: (F, 4) mesh planes in the part frame.
      x: (3,) object-frame point.

    Returns:
      scalar signed distance, differentiable in ``x``.
    """
    import jax.numpy as jnp

    p = R.T @ (x - pos)
    d_sphere = safe_norm(p) - size[0]
    q = jnp.abs(p) - size
    d_box = safe_norm(jnp.maximum(q, 0.0)) + jnp.minimum(jnp.max(q), 0.0)
    axis_pt = jnp.array([0.0, 0.0, 1.0]) * jnp.clip(p[2], -size[1], size[1])
    d_capsule = safe_norm(p - axis_pt) - size[0]
    d_mesh = jnp.max(planes[:, :3] @ p - planes[:, 3])
    return jnp.select([kind == 0, kind == 1, kind == 2, kind == 3], [d_sphere, d_box, d_capsule, d_mesh], 1e3)


def object_sdf_jax(obj: dict, x):
    """Signed distance (> 0 outside) of an object-frame point to one object: min over parts.

    Args:
      obj: one object's slice of :meth:`PaddedObjects.jax_tree` (``kind`` (P,), ``size``,
        ``pos``, ``R``, ``planes``).
      x: (3,) object-frame point (unit scale).

    Returns:
      scalar signed distance.
    """
    import jax
    import jax.numpy as jnp

    d = jax.vmap(part_sdf_jax, in_axes=(0, 0, 0, 0, 0, None))(
        obj["kind"], obj["size"], obj["pos"], obj["R"], obj["planes"], x)
    return jnp.min(d)


def sdf_and_normal_jax(obj: dict, x):
    """Signed distance and outward unit normal (its normalised gradient) at a point.

    Args:
      obj: as :func:`object_sdf_jax`.
      x: (3,) object-frame point.

    Returns:
      ``(d, n)``: scalar distance and (3,) unit normal.
    """
    import jax
    import jax.numpy as jnp

    d, g = jax.value_and_grad(lambda y: object_sdf_jax(obj, y))(x)
    return d, g / (jnp.linalg.norm(g) + 1e-12)


# ---------------------------------------------------------------------------------------------
# Line intervals (numpy or JAX): where a family of lines crosses a part
# ---------------------------------------------------------------------------------------------


class GridLines(NamedTuple):
    """Lines ``o0 + x ax + y ay + t u`` in a part's frame, one per grid point (x, y).

    ``o0``, ``ax``, ``ay``, ``u`` are (..., 3); ``x`` and ``y`` broadcast against (..., 1, 1)
    to the grid (..., H, W) (a tactile pad: x (S, 1, 1, W), y (S, 1, H, 1)); plain lines are
    x = y = 0 with shape (1, 1). The origin is affine in (x, y), so a kind's interval needs only
    these vectors and broadcast sums, never a 3-vector per grid point: under XLA a part's
    interval fuses into one elementwise pass.
    """

    o0: object
    ax: object
    ay: object
    u: object
    x: object
    y: object

    def origin(self, k: int):
        """Coordinate k of every line origin, (..., H, W)."""
        c = lambda a: a[..., k, None, None]  # noqa: E731
        return c(self.o0) + self.x * c(self.ax) + self.y * c(self.ay)

    def direction(self, k: int):
        """Coordinate k of the direction, (..., 1, 1)."""
        return self.u[..., k, None, None]


def _safe_inv(v, xp):
    """1/v where |v| is not tiny (else 0), and the mask of non-parallel entries."""
    ok = xp.abs(v) > PARALLEL_EPS
    return xp.where(ok, 1.0 / xp.where(ok, v, 1.0), 0.0), ok


def _slab(o, u, half, xp):
    """Interval of the line o + t u inside |p| <= half (one axis, broadcasting)."""
    inv, ok = _safe_inv(u, xp)
    t1 = (-half - o) * inv
    t2 = (half - o) * inv
    inside = xp.abs(o) <= half
    lo = xp.where(ok, xp.minimum(t1, t2), xp.where(inside, -BIG, BIG))
    hi = xp.where(ok, xp.maximum(t1, t2), xp.where(inside, BIG, -BIG))
    return lo, hi


def _quadric(a, b, c, xp):
    """Roots interval of a t^2 + 2 b t + c <= 0 (a > 0); empty (lo > hi) when no real root."""
    disc = b * b - a * c
    sq = xp.sqrt(xp.maximum(disc, 0.0))
    inv_a = 1.0 / xp.maximum(a, PARALLEL_EPS)
    hit = disc >= 0
    return xp.where(hit, (-b - sq) * inv_a, BIG), xp.where(hit, (-b + sq) * inv_a, -BIG)


def _size(size, k):
    """Size entry k of (..., 3) part sizes as (..., 1, 1), broadcasting against the grid."""
    return size[..., k, None, None]


def _sphere_interval(size, planes, lines: GridLines, xp):
    """Sphere of radius r: the quadric |o + t u|^2 = r^2, in units of r."""
    inv_r = 1.0 / _size(size, 0)
    o = [lines.origin(k) * inv_r for k in range(3)]
    u = [lines.direction(k) * inv_r for k in range(3)]
    a = u[0] * u[0] + u[1] * u[1] + u[2] * u[2]
    b = o[0] * u[0] + o[1] * u[1] + o[2] * u[2]
    c = o[0] * o[0] + o[1] * o[1] + o[2] * o[2] - 1.0
    return _quadric(a, b, c, xp)


def _box_interval(size, planes, lines: GridLines, xp):
    """Box: the intersection of three slabs."""
    lo, hi = _slab(lines.origin(0), lines.direction(0), _size(size, 0), xp)
    for k in (1, 2):
        k_lo, k_hi = _slab(lines.origin(k), lines.direction(k), _size(size, k), xp)
        lo, hi = xp.maximum(lo, k_lo), xp.minimum(hi, k_hi)
    return lo, hi


def _capsule_interval(size, planes, lines: GridLines, xp):
    """Capsule about z: a finite cylinder and two end spheres; convex, so one interval."""
    (ox, oy, oz), (ux, uy, uz) = [lines.origin(k) for k in range(3)], [lines.direction(k) for k in range(3)]
    radius, half = _size(size, 0), _size(size, 1)
    # Finite cylinder: infinite cylinder about z, clipped to |z| <= half.
    a = ux * ux + uy * uy
    b = ox * ux + oy * uy
    c = ox * ox + oy * oy - radius * radius
    along_axis = a <= PARALLEL_EPS
    c_lo, c_hi = _quadric(a, b, c, xp)
    c_lo = xp.where(along_axis, xp.where(c <= 0, -BIG, BIG), c_lo)
    c_hi = xp.where(along_axis, xp.where(c <= 0, BIG, -BIG), c_hi)
    s_lo, s_hi = _slab(oz, uz, half, xp)
    cyl_lo, cyl_hi = xp.maximum(c_lo, s_lo), xp.minimum(c_hi, s_hi)
    u_sq = ux * ux + uy * uy + uz * uz
    intervals = [(cyl_lo, cyl_hi)]
    for sign in (1.0, -1.0):  # end spheres at z = +-half
        oz_c = oz - sign * half
        intervals.append(_quadric(u_sq, b + oz_c * uz, c + oz_c * oz_c, xp))
    lo = xp.full_like(cyl_lo, BIG)
    hi = xp.full_like(cyl_lo, -BIG)
    for p_lo, p_hi in intervals:
        nonempty = p_lo <= p_hi
        lo = xp.where(nonempty, xp.minimum(lo, p_lo), lo)
        hi = xp.where(nonempty, xp.maximum(hi, p_hi), hi)
    return lo, hi


def _mesh_interval(size, planes, lines: GridLines, xp):
    """Convex hull as half-spaces n . p <= d: Cyrus-Beck line clipping.

    Plane f bounds t by (d - n . o) / (n . u), affine in the grid point:
    (d - n . o0 - x n . ax - y n . ay) / (n . u). Planes facing against u (n . u < 0) bound t
    from below, the others from above; padding planes (n = 0, d > 0) bound nothing.
    """
    n = planes[..., :3]  # (..., F, 3)
    d = planes[..., 3]  # (..., F)
    # n . v per face as one contraction, computed once (a sum XLA would fuse into, and redo
    # for, every grid point); full float32, as GPUs would otherwise round matmuls to TF32.
    full = {} if xp is np else {"precision": "highest"}
    dot = lambda v: xp.einsum("...fk,...k->...f", n, v, **full)  # noqa: E731 (..., F)
    n_u = dot(lines.u)
    inv, ok = _safe_inv(n_u, xp)
    base = d - dot(lines.o0)
    n_ax, n_ay = dot(lines.ax), dot(lines.ay)
    entering = n_u < -PARALLEL_EPS
    exiting = n_u > PARALLEL_EPS
    shape = np.broadcast_shapes(n_u.shape[:-1] + (1, 1), np.shape(lines.x), np.shape(lines.y))
    lo = xp.full(shape, -BIG, n_u.dtype)
    hi = xp.full(shape, BIG, n_u.dtype)
    # Faces one at a time (unrolled): a running max/min of per-face maps, which XLA fuses into
    # one pass without the (..., F, H, W) stack a vectorised max over F would allocate.
    for f in range(n_u.shape[-1]):
        c = lambda a: a[..., f, None, None]  # noqa: E731 coefficient of face f
        num = c(base) - c(n_ax) * lines.x - c(n_ay) * lines.y
        t = num * c(inv)
        outside_parallel = ~c(ok) & (num < 0)
        lo = xp.maximum(lo, xp.where(c(entering), t, xp.where(outside_parallel, BIG, -BIG)))
        hi = xp.minimum(hi, xp.where(c(exiting), t, xp.where(outside_parallel, -BIG, BIG)))
    return lo, hi


#: The line interval of each kind (same keys as ``KIND_CODES``).
_LINE_INTERVALS = {"sphere": _sphere_interval, "box": _box_interval, "capsule": _capsule_interval,
                   "mesh": _mesh_interval}


def line_interval(kind: str, size, planes, lines: GridLines, xp=np):
    """Interval ``[lo, hi]`` of line parameters t inside one part, for a grid of lines.

    Exact per kind (quadric roots, slabs, half-space clipping); ``lo > hi`` where a line misses.
    The tactile renderer's depth maps come from here (``xp=jax.numpy``, traced once per kind);
    ``tests/test_geometry.py`` checks the interval's ends against :func:`local_signed_distance`.

    Args:
      kind: a ``KIND_CODES`` name.
      size: (..., 3) padded sizes (:func:`pad_parts` convention, scaled).
      planes: (..., F, 4) part-frame face planes (meshes; ignored by other kinds).
      lines: the lines in the part frame (:class:`GridLines`).
      xp: the array module, ``numpy`` or ``jax.numpy``.

    Returns:
      ``(lo, hi)``, each (..., H, W); a miss is ``lo > hi``, unbounded ends are ``+-BIG``.

    Raises:
      ValueError: an unknown kind.
    """
    try:
        interval = _LINE_INTERVALS[kind]
    except KeyError:
        raise ValueError(f"unknown part kind {kind!r}; known: {', '.join(KIND_CODES)}") from None
    return interval(size, planes, lines, xp)
