"""Test-only oracle of the tactile renderer: plain numpy (float64), one world and one part at a time.

It exists to test the jitted/vmapped path (``dexfactory.tactile.render_batch``, whose line
intervals are the geometry kernel's ``scene.geometry.line_interval``): the same model written
the straightforward way, loops over worlds, sensors and parts, each part's line interval
computed in its own frame with its own per-kind formulas (meshes by clipping against each
half-space in turn).

Independent of the kernel on purpose: an oracle that shared the kernel's line intervals would
check that code against itself. It shares only the inputs,
:class:`~dexfactory.tactile.geometry.PartsByKind` (the kernel's padded layout).
A new part kind needs a case here only for this check (``_INTERVALS``); the package never
imports this module. ``tests/test_tactile_scene.py`` checks the renderer against the kernel's
signed distance as well.
"""

from __future__ import annotations

import numpy as np

from dexfactory.scene.frames import quat_to_mat
from dexfactory.tactile.config import TactileConfig
from dexfactory.tactile.geometry import PartsByKind
from dexfactory.tactile.render import TactileFrame


def _quadric_interval(a, b, c):
    """Interval of a t^2 + 2 b t + c <= 0, or (inf, -inf) where empty."""
    disc = b * b - a * c
    hit = disc >= 0
    sq = np.sqrt(np.where(hit, disc, 0.0))
    return np.where(hit, (-b - sq) / a, np.inf), np.where(hit, (-b + sq) / a, -np.inf)


def _ellipsoid(o, u, radii):
    O, U = o / radii, u / radii
    return _quadric_interval(U @ U, O @ U, np.einsum("...k,...k", O, O) - 1.0)


def _box(o, u, half):
    lo = np.full(o.shape[:-1], -np.inf)
    hi = np.full(o.shape[:-1], np.inf)
    for k in range(len(u)):
        if abs(u[k]) > 1e-9:
            t1, t2 = (-half[k] - o[..., k]) / u[k], (half[k] - o[..., k]) / u[k]
            lo, hi = np.maximum(lo, np.minimum(t1, t2)), np.minimum(hi, np.maximum(t1, t2))
        else:
            outside = np.abs(o[..., k]) > half[k]
            lo, hi = np.where(outside, np.inf, lo), np.where(outside, -np.inf, hi)
    return lo, hi


def _capsule(o, u, radius, half):
    pieces = []
    a = u[0] ** 2 + u[1] ** 2
    c = o[..., 0] ** 2 + o[..., 1] ** 2 - radius**2
    if a > 1e-9:
        lo, hi = _quadric_interval(a, o[..., 0] * u[0] + o[..., 1] * u[1], c)
    else:
        lo, hi = np.where(c <= 0, -np.inf, np.inf), np.where(c <= 0, np.inf, -np.inf)
    z_lo, z_hi = _box(o[..., 2:], u[2:], np.array([half]))
    pieces.append((np.maximum(lo, z_lo), np.minimum(hi, z_hi)))
    for centre in (half, -half):
        shifted = o - np.array([0.0, 0.0, centre])
        pieces.append(_quadric_interval(u @ u, shifted @ u, np.einsum("...k,...k", shifted, shifted) - radius**2))
    lo = np.full(o.shape[:-1], np.inf)
    hi = np.full(o.shape[:-1], -np.inf)
    for p_lo, p_hi in pieces:
        ok = p_lo <= p_hi
        lo, hi = np.where(ok, np.minimum(lo, p_lo), lo), np.where(ok, np.maximum(hi, p_hi), hi)
    return lo, hi


def _convex_planes(o, u, planes):
    lo = np.full(o.shape[:-1], -np.inf)
    hi = np.full(o.shape[:-1], np.inf)
    for nx, ny, nz, d in planes:
        n = np.array([nx, ny, nz])
        denom, num = n @ u, d - o @ n
        if denom < -1e-9:
            lo = np.maximum(lo, num / denom)
        elif denom > 1e-9:
            hi = np.minimum(hi, num / denom)
        else:
            lo, hi = np.where(num < 0, np.inf, lo), np.where(num < 0, -np.inf, hi)
    return lo, hi


def _in_part_frame(o, u, pos, quat):
    rot = quat_to_mat(quat)
    return (o - pos) @ rot, u @ rot


#: The oracle's own line interval per kind, from part-frame lines and the padded size/planes.
_INTERVALS = {
    "sphere": lambda o, u, size, planes: _ellipsoid(o, u, np.full(3, size[0])),
    "box": lambda o, u, size, planes: _box(o, u, size),
    "capsule": lambda o, u, size, planes: _capsule(o, u, size[0], size[1]),
    "mesh": lambda o, u, size, planes: _convex_planes(o, u, planes),
}


def _intervals(arrays: PartsByKind, o, u):
    """Every valid part's interval of the lines o + t u (object frame)."""
    out = []
    for kind, g in arrays.groups.items():
        for i in np.flatnonzero(g.valid):
            out.append(_INTERVALS[kind](*_in_part_frame(o, u, g.pos[i], g.quat[i]), g.size[i], g.planes[i]))
    return out


def _world(arrays: PartsByKind, b: int) -> PartsByKind:
    """World b's float64 arrays (the arrays themselves when not batched)."""
    pick = (lambda a: np.asarray(a, float)[b]) if arrays.batched else (lambda a: np.asarray(a, float))
    return PartsByKind({k: type(g)(*(pick(a) for a in g)) for k, g in arrays.groups.items()})


def depth_numpy(pad_pos, pad_quat, obj_pos, obj_quat, arrays: PartsByKind, config: TactileConfig | None = None,
                *, pad_size=None, thickness=None) -> np.ndarray:
    """Depth maps (B, S, H, W), float64, for the same inputs as ``render_batch``.

    Args:
      pad_pos, pad_quat, obj_pos, obj_quat, arrays, config, pad_size, thickness: as ``render_batch``.

    Returns:
      (B, S, H, W) float64 depth maps.
    """
    config = config or TactileConfig()
    pad_pos, pad_quat = np.asarray(pad_pos, float), np.asarray(pad_quat, float)
    n_worlds, n_sensors = pad_pos.shape[:2]
    sizes = np.broadcast_to(np.asarray(config.pad_size if pad_size is None else pad_size, float), (n_sensors, 2))
    thicks = np.broadcast_to(np.asarray(config.thickness if thickness is None else thickness, float), (n_sensors,))
    W, H = config.width, config.height
    out = np.zeros((n_worlds, n_sensors, H, W))
    for b in range(n_worlds):
        arr = _world(arrays, b)
        obj_rot = quat_to_mat(obj_quat[b])
        for s in range(n_sensors):
            pad_rot = quat_to_mat(pad_quat[b, s])
            xs = (np.arange(W) + 0.5) / W * sizes[s, 0] - sizes[s, 0] / 2
            ys = sizes[s, 1] / 2 - (np.arange(H) + 0.5) / H * sizes[s, 1]
            X, Y = np.meshgrid(xs, ys)  # (H, W)
            world = pad_pos[b, s] + X[..., None] * pad_rot[:, 0] + Y[..., None] * pad_rot[:, 1]
            world = world + config.surface_offset * pad_rot[:, 2]  # the undeformed gel surface
            o = (world - obj_pos[b]) @ obj_rot  # object frame
            u = pad_rot[:, 2] @ obj_rot
            intervals = _intervals(arr, o, u)
            T = thicks[s]
            for lo, hi in intervals:
                reaches = (lo <= hi) & (hi >= -T)
                out[b, s] = np.maximum(out[b, s], np.where(reaches, np.clip(-lo, 0.0, T), 0.0))
    return out


def render_numpy(pad_pos, pad_quat, obj_pos, obj_quat, arrays: PartsByKind, config: TactileConfig | None = None,
                 *, pad_size=None, thickness=None) -> TactileFrame:
    """The whole frame (depth, contact, force, centroid) in numpy float64.

    Args:
      pad_pos, pad_quat, obj_pos, obj_quat, arrays, config, pad_size, thickness: as ``render_batch``.

    Returns:
      A float64 :class:`TactileFrame`.
    """
    config = config or TactileConfig()
    depth = depth_numpy(pad_pos, pad_quat, obj_pos, obj_quat, arrays, config, pad_size=pad_size, thickness=thickness)
    n_sensors = depth.shape[1]
    sizes = np.broadcast_to(np.asarray(config.pad_size if pad_size is None else pad_size, float), (n_sensors, 2))
    H, W = depth.shape[-2:]
    contact = depth > config.contact_threshold
    area = sizes[:, 0] * sizes[:, 1] / (W * H)
    force = config.stiffness * depth.sum(axis=(-2, -1)) * area
    xs = (np.arange(W) + 0.5) / W * sizes[:, :1] - sizes[:, :1] / 2  # (S, W)
    ys = sizes[:, 1:] / 2 - (np.arange(H) + 0.5) / H * sizes[:, 1:]  # (S, H)
    weight = np.where(contact, depth, 0.0)
    total = weight.sum(axis=(-2, -1))
    in_contact = contact.any(axis=(-2, -1))
    with np.errstate(invalid="ignore", divide="ignore"):
        cx = (weight * xs[:, None, :]).sum(axis=(-2, -1)) / total
        cy = (weight * ys[:, :, None]).sum(axis=(-2, -1)) / total
    centroid = np.where(in_contact[..., None], np.stack([cx, cy], -1), np.nan)
    return TactileFrame(depth, contact, force, centroid, in_contact)
