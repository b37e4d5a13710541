"""JAX tactile renderer: per-fingertip depth maps of an object pressed into a virtual gel pad.

Model. Each sensor is a flat elastic pad of thickness T. Pad frame: origin at the pad centre on
the undeformed pad surface, +z the outward normal, the pad spans x in +-w/2, y in +-h/2. For each
taxel (x, y) the renderer intersects the line (x, y, z) with every convex part of the object
(the geometry kernel's exact line interval, :func:`dexfactory.scene.geometry.line_interval`:
quadric roots, slabs, half-space clipping for convex meshes), giving the interval [z_lo, z_hi]
the part occupies. The object surface facing the pad is z_lo; its depth below the undeformed
surface is ``clip(-z_lo, 0, T)``, counted only where the part reaches into the gel layer
(z_hi >= -T), so an object on the far side of the finger is unseen.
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

from dexfactory.batching import to_device
from dexfactory.errors import AssetError, DexfactoryError
from dexfactory.scene.frames import quat_to_mat_jax
from dexfactory.scene.geometry import BIG, GridLines, line_interval
from dexfactory.tactile.config import TactileConfig
from dexfactory.tactile.geometry import PartsByKind

#: Taxels (worlds x sensors x H x W) rendered per device call; larger batches are split so that
#: device memory stays bounded (2^28: 116k worlds of 3 sensors at 32x24, 1,165 at 320x240).
MAX_TAXELS_PER_CALL = 2**28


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


def _dot(spec: str, a: jax.Array, b: jax.Array) -> jax.Array:
    """einsum in full float32: GPUs would otherwise round matmul inputs to TF32 (~1e-3)."""
    return jnp.einsum(spec, a, b, precision=jax.lax.Precision.HIGHEST)


def _to_part(line: GridLines, pos: jax.Array, quat: jax.Array) -> GridLines:
    """Taxel lines (S pads, object frame) in the frames of parts (P,): (S, P, 3) vectors.

    Only the origin and axis vectors are rotated; the taxel grid stays (x, y) coefficients.
    """
    rot = quat_to_mat_jax(quat)  # (P,3,3), part -> object
    o0 = _dot("sk,pkj->spj", line.o0, rot) - _dot("pk,pkj->pj", pos, rot)[None]
    ax = _dot("sk,pkj->spj", line.ax, rot)
    ay = _dot("sk,pkj->spj", line.ay, rot)
    u = _dot("sk,pkj->spj", line.u, rot)
    return GridLines(o0, ax, ay, u, line.x, line.y)


def _depth_from_interval(lo, hi, thickness):
    """Depth of the part's near surface below the pad surface, 0 where it misses the gel."""
    reaches = (lo <= hi) & (hi >= -thickness)
    return jnp.where(reaches, jnp.clip(-lo, 0.0, thickness), 0.0)


def _taxel_coords(pad_size: jax.Array, width: int, height: int) -> tuple[jax.Array, jax.Array]:
    """Pad-frame taxel centres: xs (S, W) left to right, ys (S, H) top (+y) to bottom."""
    fx = (jnp.arange(width, dtype=jnp.float32) + 0.5) / width - 0.5
    fy = 0.5 - (jnp.arange(height, dtype=jnp.float32) + 0.5) / height
    return pad_size[:, :1] * fx[None], pad_size[:, 1:2] * fy[None]


def depth_world(pad_pos, pad_quat, pad_size, thickness, obj_pos, obj_quat, arrays: PartsByKind, width, height,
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
      arrays: the object's :class:`PartsByKind`.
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
    line = GridLines(o0, ax, ay, u, xs[:, None, None, :], ys[:, None, :, None])  # x (S,1,1,W), y (S,1,H,1)
    thick = thickness[:, None, None, None]  # (S,1,1,1) broadcasts over (S,P,H,W)
    depth = jnp.zeros((pad_pos.shape[0], height, width), jnp.float32)
    for kind, group in arrays.groups.items():
        if not group.valid.shape[0]:
            continue
        lo, hi = line_interval(kind, group.size, group.planes, _to_part(line, group.pos, group.quat), jnp)
        part_depth = jnp.where(group.valid[None, :, None, None], _depth_from_interval(lo, hi, thick), 0.0)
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
    return to_device(value)


def render_batch(
    pad_pos,
    pad_quat,
    obj_pos,
    obj_quat,
    object_arrays: PartsByKind,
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
      object_arrays: one object's or a (B,)-stacked :class:`PartsByKind`.
      config: grid, threshold and stiffness (default ``TactileConfig()``).
      pad_size: (S, 2) m.
      thickness: (S,) m.

    Returns:
      A :class:`TactileFrame` with a leading (B,) axis.

    Raises:
      AssetError: ``object_arrays`` is not an :class:`PartsByKind`.
    """
    config = config or TactileConfig()
    pad_pos = to_device(pad_pos, np.float32)
    pad_quat = to_device(pad_quat, np.float32)
    obj_pos = to_device(obj_pos, np.float32)
    obj_quat = to_device(obj_quat, np.float32)
    if pad_pos.ndim != 3 or pad_pos.shape[-1] != 3 or pad_quat.shape != pad_pos.shape[:2] + (4,):
        raise DexfactoryError(
            f"render_batch: pad_pos must be (B,S,3) and pad_quat (B,S,4), got {pad_pos.shape} and {pad_quat.shape}"
        )
    if obj_pos.shape != (pad_pos.shape[0], 3) or obj_quat.shape != (pad_pos.shape[0], 4):
        raise DexfactoryError(
            f"render_batch: obj_pos must be (B,3) and obj_quat (B,4) with B={pad_pos.shape[0]}, "
            f"got {obj_pos.shape} and {obj_quat.shape}"
        )
    if not isinstance(object_arrays, PartsByKind):
        raise AssetError("render_batch: object_arrays must come from dexfactory.tactile.object_arrays(obj, scale)")
    n_sensors = pad_pos.shape[1]
    size = _per_sensor(pad_size, (n_sensors, 2), config.pad_size, "pad_size")
    thick = _per_sensor(thickness, (n_sensors,), config.thickness, "thickness")
    arrays = jax.tree.map(to_device, object_arrays)
    run = _compiled(config.width, config.height, object_arrays.batched)
    scalars = (np.float32(config.contact_threshold), np.float32(config.stiffness), np.float32(config.surface_offset))
    n_worlds = pad_pos.shape[0]
    chunk = max(1, MAX_TAXELS_PER_CALL // (n_sensors * config.width * config.height))
    if n_worlds <= chunk:
        return run(pad_pos, pad_quat, size, thick, obj_pos, obj_quat, arrays, *scalars)
    # Bound device memory: equal chunks (the last one padded, so one compile serves all).
    pieces = []
    for start in range(0, n_worlds, chunk):
        rows = jnp.minimum(jnp.arange(start, start + chunk), n_worlds - 1)
        take = lambda a: a[rows]  # noqa: E731
        chunk_arrays = jax.tree.map(take, arrays) if object_arrays.batched else arrays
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
