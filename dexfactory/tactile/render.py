"""JAX tactile renderer: per-fingertip depth maps of an object pressed into a virtual gel pad.

Model. Each sensor is a flat elastic pad of thickness T. Pad frame: origin at the pad centre on
the undeformed pad surface, +z the outward normal, the pad spans x in +-w/2, y in +-h/2. For each
taxel (x, y) the renderer intersects the line (x, y, z) with every convex part of the object
(exactly: analytic for sphere/ellipsoid/box/capsule, half-space clipping for convex mesh pieces),
giving the interval [z_lo, z_hi] the part occupies. The object surface facing the pad is z_lo;
its depth below the undeformed surface is ``clip(-z_lo, 0, T)``, counted only where the part
reaches into the gel layer (z_hi >= -T), so an object on the far side of the finger is unseen.
The depth of the object is the max over parts (the first hit of the union). Equivalently: cast
a ray from the gel base (z = -T) outward along the normal, depth = T - distance to the first
point where the object's signed distance is <= 0 (0 when none within T).

Derived quantities (:func:`summarize`): contact = depth > threshold; normal force = stiffness x
sum(depth) x taxel area (linear elastic, see ``config.DEFAULT_STIFFNESS``); contact centroid =
depth-weighted mean of the contact taxels' pad (x, y), NaN with ``in_contact`` False when no
taxel is in contact.

Image layout: depth[..., j, i] is the taxel at x_i = -w/2 + (i + 0.5) w/W (left to right) and
y_j = +h/2 - (j + 0.5) h/H (top row = +y): the pad seen from outside, looking down its normal.
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from dexfactory.errors import AssetError, DexfactoryError
from dexfactory.scene.frames import quat_to_mat_jax
from dexfactory.tactile.config import TactileConfig
from dexfactory.tactile.geometry import ObjectArrays

#: Stand-in for an infinite ray parameter (m); finite so that 0 * BIG stays 0.
BIG = 1.0e6
#: Taxels (worlds x sensors x H x W) rendered per device call; larger batches are split so that
#: device memory stays bounded (2^28: 116k worlds of 3 sensors at 32x24, 1,165 at 320x240).
MAX_TAXELS_PER_CALL = 2**28
#: Below this |cos| a ray counts as parallel to a plane / axis.
PARALLEL_EPS = 1.0e-9


class TactileFrame(NamedTuple):
    """Tactile readings of S sensors (leading batch axes ``...`` as given). A JAX pytree."""

    depth: jax.Array  # (..., S, H, W) float32, m, in [0, thickness]
    contact: jax.Array  # (..., S, H, W) bool, depth > contact_threshold
    force: jax.Array  # (..., S) float32, N, total normal force estimate
    centroid: jax.Array  # (..., S, 2) float32, m, pad frame (x, y); NaN where not in contact
    in_contact: jax.Array  # (..., S) bool, any taxel in contact

    def numpy(self) -> "TactileFrame":
        """The same frame as numpy arrays (for storage, plotting).

        Returns:
          A :class:`TactileFrame` of numpy arrays.
        """
        return TactileFrame(*(np.asarray(a) for a in self))


# ---------------------------------------------------------------------------------------------
# Small JAX geometry helpers
# ---------------------------------------------------------------------------------------------


def _safe_inv(v: jax.Array) -> tuple[jax.Array, jax.Array]:
    """1/v where |v| is not tiny (else 0) and the mask of non-parallel entries."""
    ok = jnp.abs(v) > PARALLEL_EPS
    return jnp.where(ok, 1.0 / jnp.where(ok, v, 1.0), 0.0), ok


def _slab(o: jax.Array, u: jax.Array, half: jax.Array) -> tuple[jax.Array, jax.Array]:
    """Interval of the line o + t u inside |p| <= half (one axis, broadcasting)."""
    inv, ok = _safe_inv(u)
    t1 = (-half - o) * inv
    t2 = (half - o) * inv
    inside = jnp.abs(o) <= half
    lo = jnp.where(ok, jnp.minimum(t1, t2), jnp.where(inside, -BIG, BIG))
    hi = jnp.where(ok, jnp.maximum(t1, t2), jnp.where(inside, BIG, -BIG))
    return lo, hi


def _quadric(a: jax.Array, b: jax.Array, c: jax.Array) -> tuple[jax.Array, jax.Array]:
    """Roots interval of a t^2 + 2 b t + c <= 0 (a > 0); empty (lo > hi) when no real root."""
    disc = b * b - a * c
    sq = jnp.sqrt(jnp.maximum(disc, 0.0))
    inv_a = 1.0 / jnp.maximum(a, PARALLEL_EPS)
    hit = disc >= 0
    return jnp.where(hit, (-b - sq) * inv_a, BIG), jnp.where(hit, (-b + sq) * inv_a, -BIG)


def _dot(spec: str, a: jax.Array, b: jax.Array) -> jax.Array:
    """einsum in full float32: GPUs would otherwise round matmul inputs to TF32 (~1e-3)."""
    return jnp.einsum(spec, a, b, precision=jax.lax.Precision.HIGHEST)


class _Line(NamedTuple):
    """The taxel lines of S pads in one frame: origin o0 + x ax + y ay, direction u (all (S,3))."""

    o0: jax.Array
    ax: jax.Array
    ay: jax.Array
    u: jax.Array
    xs: jax.Array  # (S, W)
    ys: jax.Array  # (S, H)


def _to_part(line: _Line, pos: jax.Array, quat: jax.Array):
    """Taxel lines in the frames of parts (P,...), one array per coordinate.

    Returns origins ``o`` and directions ``u``: three arrays each, (S,P,H,W) and (S,P,1,1). The
    origin is affine in the taxel (x, y), so only (S,P,3) coefficient vectors are rotated, and
    the per-coordinate maps are plain broadcast sums: everything downstream is elementwise, so
    XLA fuses a part's intersection into one pass with no per-taxel 3-vectors in memory.
    """
    rot = quat_to_mat_jax(quat)  # (P,3,3), part -> object
    o0 = _dot("sk,pkj->spj", line.o0, rot) - _dot("pk,pkj->pj", pos, rot)[None]
    ax = _dot("sk,pkj->spj", line.ax, rot)
    ay = _dot("sk,pkj->spj", line.ay, rot)
    u = _dot("sk,pkj->spj", line.u, rot)
    x = line.xs[:, None, None, :]  # (S,1,1,W)
    y = line.ys[:, None, :, None]  # (S,1,H,1)
    c = lambda a, k: a[:, :, k, None, None]  # noqa: E731 (S,P,1,1) coordinate k
    origins = [c(o0, k) + x * c(ax, k) + y * c(ay, k) for k in range(3)]
    return origins, [c(u, k) for k in range(3)]


def _depth_from_interval(lo, hi, thickness):
    """Depth of the part's near surface below the pad surface, 0 where it misses the gel."""
    reaches = (lo <= hi) & (hi >= -thickness)
    return jnp.where(reaches, jnp.clip(-lo, 0.0, thickness), 0.0)


def _per_part(values: jax.Array, k: int) -> jax.Array:
    """Column k of a (P, n) part parameter as (1,P,1,1), broadcasting against (S,P,H,W)."""
    return values[None, :, k, None, None]


def _ellipsoid_depth(line: _Line, arrays: ObjectArrays, thickness):
    o, u = _to_part(line, arrays.ellip_pos, arrays.ellip_quat)
    inv_r = [1.0 / _per_part(arrays.ellip_radii, k) for k in range(3)]
    O = [o[k] * inv_r[k] for k in range(3)]
    U = [u[k] * inv_r[k] for k in range(3)]
    a = U[0] * U[0] + U[1] * U[1] + U[2] * U[2]
    b = O[0] * U[0] + O[1] * U[1] + O[2] * U[2]
    c = O[0] * O[0] + O[1] * O[1] + O[2] * O[2] - 1.0
    lo, hi = _quadric(a, b, c)
    return _depth_from_interval(lo, hi, thickness), arrays.ellip_valid


def _box_depth(line: _Line, arrays: ObjectArrays, thickness):
    o, u = _to_part(line, arrays.box_pos, arrays.box_quat)
    lo, hi = _slab(o[0], u[0], _per_part(arrays.box_half, 0))
    for k in (1, 2):
        k_lo, k_hi = _slab(o[k], u[k], _per_part(arrays.box_half, k))
        lo, hi = jnp.maximum(lo, k_lo), jnp.minimum(hi, k_hi)
    return _depth_from_interval(lo, hi, thickness), arrays.box_valid


def _capsule_depth(line: _Line, arrays: ObjectArrays, thickness):
    (ox, oy, oz), (ux, uy, uz) = _to_part(line, arrays.caps_pos, arrays.caps_quat)
    radius = _per_part(arrays.caps_size, 0)
    half = _per_part(arrays.caps_size, 1)
    # Finite cylinder: infinite cylinder about z, clipped to |z| <= half.
    a = ux * ux + uy * uy
    b = ox * ux + oy * uy
    c = ox * ox + oy * oy - radius * radius
    along_axis = a <= PARALLEL_EPS
    c_lo, c_hi = _quadric(a, b, c)
    c_lo = jnp.where(along_axis, jnp.where(c <= 0, -BIG, BIG), c_lo)
    c_hi = jnp.where(along_axis, jnp.where(c <= 0, BIG, -BIG), c_hi)
    s_lo, s_hi = _slab(oz, uz, half)
    cyl_lo, cyl_hi = jnp.maximum(c_lo, s_lo), jnp.minimum(c_hi, s_hi)
    # End caps: spheres at z = +-half.
    u_sq = ux * ux + uy * uy + uz * uz
    intervals = [(cyl_lo, cyl_hi)]
    for sign in (1.0, -1.0):
        oz_c = oz - sign * half
        intervals.append(_quadric(u_sq, b + oz_c * uz, c + oz_c * oz_c))
    # A capsule is convex: the union of its pieces' intervals is one interval.
    lo = jnp.full_like(cyl_lo, BIG)
    hi = jnp.full_like(cyl_lo, -BIG)
    for p_lo, p_hi in intervals:
        nonempty = p_lo <= p_hi
        lo = jnp.where(nonempty, jnp.minimum(lo, p_lo), lo)
        hi = jnp.where(nonempty, jnp.maximum(hi, p_hi), hi)
    return _depth_from_interval(lo, hi, thickness), arrays.caps_valid


def _mesh_depth(line: _Line, arrays: ObjectArrays, thickness):
    """Convex pieces as half-spaces n.p <= d (object frame): Cyrus-Beck line clipping.

    Along the line p = o + t u with o = o0 + x ax + y ay, plane f bounds t by
    (d - n.o) / (n.u), which is affine in the taxel (x, y): t_f = A_f + B_f x + C_f y.
    Planes facing the pad (n.u < 0) bound t from below, the others from above.
    """
    n = arrays.mesh_planes[..., :3]  # (M,F,3)
    d = arrays.mesh_planes[..., 3]  # (M,F)
    xs, ys = line.xs, line.ys
    n_u = _dot("mfk,sk->smf", n, line.u)
    inv, ok = _safe_inv(n_u)
    base = d[None] - _dot("mfk,sk->smf", n, line.o0)  # (S,M,F) = d - n.o0
    n_ax = _dot("mfk,sk->smf", n, line.ax)
    n_ay = _dot("mfk,sk->smf", n, line.ay)
    entering = n_u < -PARALLEL_EPS
    exiting = n_u > PARALLEL_EPS
    x = xs[:, None, None, :]  # (S,1,1,W)
    y = ys[:, None, :, None]  # (S,1,H,1)
    shape = (n_u.shape[0], n_u.shape[1], ys.shape[1], xs.shape[1])
    lo = jnp.full(shape, -BIG, jnp.float32)
    hi = jnp.full(shape, BIG, jnp.float32)
    # Faces one at a time (unrolled): a running max/min of per-face (S,M,H,W) maps, which XLA
    # fuses into one pass without the (S,M,F,H,W) stack a vectorised max over F would allocate.
    for f in range(n_u.shape[2]):
        c = lambda a: a[:, :, f, None, None]  # noqa: E731 (S,M) coefficient of face f
        num = c(base) - c(n_ax) * x - c(n_ay) * y  # (S,M,H,W)
        t = num * c(inv)
        outside_parallel = ~c(ok) & (num < 0)
        lo = jnp.maximum(lo, jnp.where(c(entering), t, jnp.where(outside_parallel, BIG, -BIG)))
        hi = jnp.minimum(hi, jnp.where(c(exiting), t, jnp.where(outside_parallel, -BIG, BIG)))
    return _depth_from_interval(lo, hi, thickness), arrays.mesh_valid


def _taxel_coords(pad_size: jax.Array, width: int, height: int) -> tuple[jax.Array, jax.Array]:
    """Pad-frame taxel centres: xs (S, W) left to right, ys (S, H) top (+y) to bottom."""
    fx = (jnp.arange(width, dtype=jnp.float32) + 0.5) / width - 0.5
    fy = 0.5 - (jnp.arange(height, dtype=jnp.float32) + 0.5) / height
    return pad_size[:, :1] * fx[None], pad_size[:, 1:2] * fy[None]


def depth_world(pad_pos, pad_quat, pad_size, thickness, obj_pos, obj_quat, arrays: ObjectArrays, width, height,
                surface_offset=0.0):
    """Depth maps (S, H, W) of one world; see the module docstring for the model.

    ``surface_offset`` (m) moves the undeformed gel surface out along the pad normal.

    Args:
      pad_pos: (S, 3) pad centres, world frame.
      pad_quat: (S, 4) wxyz.
      pad_size: (S, 2) m.
      thickness: (S,) gel thickness, m.
      obj_pos: (3,) object position.
      obj_quat: (4,) object orientation.
      arrays: the object's :class:`ObjectArrays`.
      width: W taxels.
      height: H taxels.
      surface_offset: m.

    Returns:
      (S, H, W) depth maps, m.
    """
    pad_rot = quat_to_mat_jax(pad_quat)  # (S,3,3) pad -> world
    obj_rot = quat_to_mat_jax(obj_quat)  # (3,3) object -> world
    axes = _dot("kj,skc->sjc", obj_rot, pad_rot)  # pad axes (columns) in the object frame
    ax, ay, u = axes[..., 0], axes[..., 1], axes[..., 2]
    o0 = _dot("sk,kj->sj", pad_pos - obj_pos, obj_rot) + surface_offset * u  # (S,3) gel surface centre
    xs, ys = _taxel_coords(pad_size, width, height)
    line = _Line(o0, ax, ay, u, xs, ys)
    thick = thickness[:, None, None, None]  # (S,1,1,1) broadcasts over (S,P,H,W)
    depth = jnp.zeros((pad_pos.shape[0], height, width), jnp.float32)
    pieces = []
    if arrays.ellip_valid.shape[0]:
        pieces.append(_ellipsoid_depth(line, arrays, thick))
    if arrays.box_valid.shape[0]:
        pieces.append(_box_depth(line, arrays, thick))
    if arrays.caps_valid.shape[0]:
        pieces.append(_capsule_depth(line, arrays, thick))
    if arrays.mesh_valid.shape[0]:
        pieces.append(_mesh_depth(line, arrays, thick))
    for part_depth, valid in pieces:
        part_depth = jnp.where(valid[None, :, None, None], part_depth, 0.0)
        depth = jnp.maximum(depth, part_depth.max(axis=1))
    return depth


def summarize(depth, pad_size, contact_threshold, stiffness) -> TactileFrame:
    """Contact map, force and centroid from depth maps (..., S, H, W) of pads sized (..., S, 2).

    Args:
      depth: (..., S, H, W) m.
      pad_size: (..., S, 2) m.
      contact_threshold: m.
      stiffness: N/m^3 (force per taxel area and depth).

    Returns:
      A :class:`TactileFrame`.
    """
    depth = jnp.asarray(depth, jnp.float32)
    pad_size = jnp.asarray(pad_size, jnp.float32)
    height, width = depth.shape[-2:]
    contact = depth > contact_threshold
    area = pad_size[..., 0] * pad_size[..., 1] / (width * height)
    force = stiffness * depth.sum(axis=(-2, -1)) * area
    flat_size = pad_size.reshape(-1, 2)
    xs, ys = _taxel_coords(flat_size, width, height)
    xs = xs.reshape(pad_size.shape[:-1] + (1, width))
    ys = ys.reshape(pad_size.shape[:-1] + (height, 1))
    weight = jnp.where(contact, depth, 0.0)
    total = weight.sum(axis=(-2, -1))
    in_contact = contact.any(axis=(-2, -1))
    safe_total = jnp.where(in_contact, total, 1.0)
    cx = (weight * xs).sum(axis=(-2, -1)) / safe_total
    cy = (weight * ys).sum(axis=(-2, -1)) / safe_total
    centroid = jnp.where(in_contact[..., None], jnp.stack([cx, cy], -1), jnp.nan)
    return TactileFrame(depth, contact, force.astype(jnp.float32), centroid.astype(jnp.float32), in_contact)


@lru_cache(maxsize=None)
def _compiled(width: int, height: int, batched_object: bool):
    """One jitted, world-vmapped renderer per grid size (and object batching)."""

    def world(pad_pos, pad_quat, pad_size, thickness, obj_pos, obj_quat, arrays, surface_offset):
        return depth_world(pad_pos, pad_quat, pad_size, thickness, obj_pos, obj_quat, arrays, width, height,
                           surface_offset)

    object_axis = 0 if batched_object else None
    batched = jax.vmap(world, in_axes=(0, 0, None, None, 0, 0, object_axis, None))

    def run(pad_pos, pad_quat, pad_size, thickness, obj_pos, obj_quat, arrays, contact_threshold, stiffness,
            surface_offset):
        depth = batched(pad_pos, pad_quat, pad_size, thickness, obj_pos, obj_quat, arrays, surface_offset)
        size = jnp.broadcast_to(pad_size, depth.shape[:-2] + (2,))
        return summarize(depth, size, contact_threshold, stiffness)

    return jax.jit(run)


def _per_sensor(value, shape: tuple[int, ...], default, name: str) -> jax.Array:
    """Broadcast a per-sensor quantity (or the config default) to ``shape`` and check it."""
    try:
        value = np.broadcast_to(np.asarray(default if value is None else value, np.float32), shape)
    except ValueError as exc:
        raise DexfactoryError(f"render_batch: {name} must broadcast to {shape}") from exc
    if not np.all(np.isfinite(value)) or np.any(value <= 0):
        raise DexfactoryError(f"render_batch: {name} must be positive and finite, got {value.tolist()}")
    return jnp.asarray(value)


def render_batch(
    pad_pos,
    pad_quat,
    obj_pos,
    obj_quat,
    object_arrays: ObjectArrays,
    config: TactileConfig | None = None,
    *,
    pad_size=None,
    thickness=None,
) -> TactileFrame:
    """Render S sensors in each of B worlds (jitted; one compile per grid size and object shape).

    pad_pos (B,S,3), pad_quat (B,S,4): pad frames in the world; obj_pos (B,3), obj_quat (B,4):
    object body pose; ``object_arrays`` from :func:`geometry.object_arrays` (shared by all
    worlds) or :func:`geometry.stack_object_arrays` (one object per world). ``pad_size`` (S,2)
    and ``thickness`` (S,) default to the config's.

    Args:
      pad_pos: (B, S, 3).
      pad_quat: (B, S, 4).
      obj_pos: (B, 3).
      obj_quat: (B, 4).
      object_arrays: one object's or a (B,)-stacked :class:`ObjectArrays`.
      config: grid, threshold and stiffness (default ``TactileConfig()``).
      pad_size: (S, 2) m.
      thickness: (S,) m.

    Returns:
      A :class:`TactileFrame` with a leading (B,) axis.

    Raises:
      AssetError: ``object_arrays`` is not an :class:`ObjectArrays`.
    """
    config = config or TactileConfig()
    pad_pos = jnp.asarray(pad_pos, jnp.float32)
    pad_quat = jnp.asarray(pad_quat, jnp.float32)
    obj_pos = jnp.asarray(obj_pos, jnp.float32)
    obj_quat = jnp.asarray(obj_quat, jnp.float32)
    if pad_pos.ndim != 3 or pad_pos.shape[-1] != 3 or pad_quat.shape != pad_pos.shape[:2] + (4,):
        raise DexfactoryError(
            f"render_batch: pad_pos must be (B,S,3) and pad_quat (B,S,4), got {pad_pos.shape} and {pad_quat.shape}"
        )
    if obj_pos.shape != (pad_pos.shape[0], 3) or obj_quat.shape != (pad_pos.shape[0], 4):
        raise DexfactoryError(
            f"render_batch: obj_pos must be (B,3) and obj_quat (B,4) with B={pad_pos.shape[0]}, "
            f"got {obj_pos.shape} and {obj_quat.shape}"
        )
    if not isinstance(object_arrays, ObjectArrays):
        raise AssetError("render_batch: object_arrays must come from dexfactory.tactile.object_arrays(obj, scale)")
    n_sensors = pad_pos.shape[1]
    size = _per_sensor(pad_size, (n_sensors, 2), config.pad_size, "pad_size")
    thick = _per_sensor(thickness, (n_sensors,), config.thickness, "thickness")
    arrays = ObjectArrays(*(jnp.asarray(a) for a in object_arrays))
    run = _compiled(config.width, config.height, object_arrays.batched)
    scalars = (jnp.float32(config.contact_threshold), jnp.float32(config.stiffness), jnp.float32(config.surface_offset))
    n_worlds = pad_pos.shape[0]
    chunk = max(1, MAX_TAXELS_PER_CALL // (n_sensors * config.width * config.height))
    if n_worlds <= chunk:
        return run(pad_pos, pad_quat, size, thick, obj_pos, obj_quat, arrays, *scalars)
    # Bound device memory: equal chunks (the last one padded, so one compile serves all).
    pieces = []
    for start in range(0, n_worlds, chunk):
        rows = jnp.minimum(jnp.arange(start, start + chunk), n_worlds - 1)
        take = lambda a: a[rows]  # noqa: E731
        chunk_arrays = ObjectArrays(*(take(a) for a in arrays)) if object_arrays.batched else arrays
        frame = run(take(pad_pos), take(pad_quat), size, thick, take(obj_pos), take(obj_quat), chunk_arrays, *scalars)
        pieces.append(frame)
    frame = TactileFrame(*(jnp.concatenate(parts)[:n_worlds] for parts in zip(*pieces)))
    return frame


# ---------------------------------------------------------------------------------------------
# Images for storage and for image models
# ---------------------------------------------------------------------------------------------


def to_uint8(depth, config: TactileConfig | None = None) -> np.ndarray:
    """Depth (..., H, W) in m -> uint8, 0 = no indentation, 255 = the full pad thickness.

    Args:
      depth: (..., H, W) m.
      config: grid, threshold and stiffness (default ``TactileConfig()``).

    Returns:
      (..., H, W) uint8.
    """
    config = config or TactileConfig()
    scaled = np.asarray(depth, np.float64) / config.thickness * 255.0
    return np.clip(np.rint(np.nan_to_num(scaled, nan=0.0)), 0, 255).astype(np.uint8)


#: GelSight-like lighting: a grey-blue gel lit by red, green and blue LEDs from three sides
#: 120 degrees apart (the DIGIT layout), grazing at 30 degrees elevation.
_BACKGROUND = np.array([0.42, 0.45, 0.50])
_LED_AZIMUTH = np.deg2rad([90.0, 210.0, 330.0])
_LED_ELEVATION = np.deg2rad(30.0)
_LED_COLOURS = np.eye(3)
_SHADING_GAIN = 1.6
_DARKENING = 0.35


def to_rgb(depth, config: TactileConfig | None = None, *, pad_size=None) -> np.ndarray:
    """GelSight-like proxy image (..., H, W, 3) uint8 from depth maps (..., H, W).

    The gel surface height is -depth; its normal comes from central differences in metres
    (taxel pitch from ``pad_size``, default the config's). Each colour channel is lit by one
    grazing LED, so slopes facing an LED brighten that colour and the contact patch shows the
    rainbow rim of a GelSight image; indentation darkens slightly with depth.

    Args:
      depth: (..., H, W) m.
      config: grid, threshold and stiffness (default ``TactileConfig()``).
      pad_size: (2,) pad extent, m.

    Returns:
      (..., H, W, 3) uint8.
    """
    config = config or TactileConfig()
    depth = np.nan_to_num(np.asarray(depth, np.float64), nan=0.0)
    height, width = depth.shape[-2:]
    size = np.asarray(config.pad_size if pad_size is None else pad_size, np.float64)
    pitch_x, pitch_y = size[..., 0] / width, size[..., 1] / height
    surface = -depth
    # Rows run from +y (top) to -y, so d/dy is minus the row gradient.
    d_row, d_col = np.gradient(surface, axis=(-2, -1))
    grad_x = d_col / np.asarray(pitch_x)[..., None, None]
    grad_y = -d_row / np.asarray(pitch_y)[..., None, None]
    normal = np.stack([-grad_x, -grad_y, np.ones_like(grad_x)], -1)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    leds = np.stack(
        [
            np.cos(_LED_ELEVATION) * np.cos(_LED_AZIMUTH),
            np.cos(_LED_ELEVATION) * np.sin(_LED_AZIMUTH),
            np.full(3, np.sin(_LED_ELEVATION)),
        ],
        -1,
    )  # (3 LEDs, xyz)
    flat = leds @ np.array([0.0, 0.0, 1.0])  # each LED's shading of the flat gel
    shade = normal @ leds.T - flat  # (..., H, W, 3): change against the flat gel
    rgb = _BACKGROUND + _SHADING_GAIN * shade @ _LED_COLOURS
    rgb *= 1.0 - _DARKENING * (depth / config.thickness)[..., None]
    return np.clip(np.rint(rgb * 255.0), 0, 255).astype(np.uint8)


__all__ = ["TactileFrame", "render_batch", "summarize", "depth_world", "to_uint8", "to_rgb", "BIG"]
