"""Tactile frames straight from a MuJoCo model/data: pad poses from the sensor bodies.

The hand's ``hand.yaml`` says which bodies carry a pad and where (``tactile_sensors``); this
module turns the bodies' world poses (``data.xpos``/``data.xquat``, valid after ``mj_forward``
or ``mj_step``) into pad frames and renders them against the object body. :func:`read_pads` is
the same reading from MJX's ``xpos``/``xquat`` inside a jitted step (no host round trip).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numpy as np

from dexfactory.batching import padded_batches
from dexfactory.errors import AssetError
from dexfactory.scene.assemble import place_hand
from dexfactory.scene.frames import quat_mul, quat_to_mat
from dexfactory.tactile.config import TactileConfig
from dexfactory.tactile.geometry import PartsByKind, group_counts, object_arrays
from dexfactory.tactile.render import TactileFrame, depth_world, render_batch, summarize


@dataclass(frozen=True)
class SensorSpec:
    """One pad: the finger it belongs to, its body, its pose in the body frame, size, thickness."""

    finger: str
    body: str
    pos: np.ndarray
    quat: np.ndarray
    size: np.ndarray
    thickness: float


def sensor_specs(hand) -> tuple[SensorSpec, ...]:
    """The pads of a hand (``Hand`` or ``HandConfig``), in ``hand.yaml`` order.

    Args:
      hand: a ``Hand`` or ``HandConfig``.

    Returns:
      One ``SensorSpec`` per pad.
    """
    config = getattr(hand, "config", hand)
    sensors = getattr(config, "tactile_sensors", None)
    if not sensors:
        raise AssetError(
            f"hand {getattr(config, 'name', '?')}: hand.yaml has no 'tactile_sensors'; add entries "
            "{finger, body, pos, quat, size, thickness} for the instrumented fingertips"
        )
    return tuple(
        SensorSpec(
            finger=s.finger,
            body=s.body,
            pos=np.asarray(s.pos, float),
            quat=np.asarray(s.quat, float) / np.linalg.norm(s.quat),
            size=np.asarray(s.size, float),
            thickness=float(s.thickness),
        )
        for s in sensors
    )


def _body_id(model: mujoco.MjModel, name: str, what: str) -> int:
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    if body < 0:
        # An assembly may have attached the hand with a name prefix ("hand/ff_distal").
        matches = [i for i in range(model.nbody) if mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, i).endswith(name)]
        if len(matches) != 1:
            raise AssetError(f"{what}: body {name!r} is not in the model; check hand.yaml / the object body name")
        body = matches[0]
    return body


class Pads(NamedTuple):
    """A hand's pads in one compiled model, as arrays (:func:`model_pads`): what :func:`pad_frames`
    and :func:`read_pads` take, inside a jitted function too."""

    body: np.ndarray  # (S,) int, the body carrying each pad
    pos: np.ndarray  # (S, 3) pad centre, body frame
    quat: np.ndarray  # (S, 4) wxyz, pad -> body
    size: np.ndarray  # (S, 2) m
    thickness: np.ndarray  # (S,) m


def model_pads(model: mujoco.MjModel, sensors) -> Pads:
    """The pads of ``sensors`` (:func:`sensor_specs`) located in ``model`` (a hand alone or a scene).

    Args:
      model: the compiled model.
      sensors: ``SensorSpec`` list.

    Returns:
      :class:`Pads`, in ``sensors`` order.

    Raises:
      AssetError: a pad's body is not in the model.
    """
    return Pads(body=np.array([_body_id(model, s.body, f"tactile sensor {s.finger}") for s in sensors], np.int32),
                pos=np.stack([s.pos for s in sensors]), quat=np.stack([s.quat for s in sensors]),
                size=np.stack([s.size for s in sensors]), thickness=np.array([s.thickness for s in sensors]))


def pad_frames(pads: Pads, xpos, xquat, xp=np):
    """World pad frames from the bodies' world poses (MuJoCo's or MJX's ``xpos``/``xquat``).

    Args:
      pads: :class:`Pads` of the model the poses are of.
      xpos: (nbody, 3) body positions.
      xquat: (nbody, 4) wxyz body orientations.
      xp: the array module (``numpy``, float64, or ``jax.numpy``, traceable).

    Returns:
      ``(pos (S, 3), quat (S, 4))``.
    """
    body_quat = xp.asarray(xquat)[pads.body]
    rot = quat_to_mat(body_quat, xp)  # (S, 3, 3) body -> world
    pos = xp.asarray(xpos)[pads.body] + (rot * xp.asarray(pads.pos)[:, None, :]).sum(-1)  # no matmul: full float32
    return pos, quat_mul(body_quat, pads.quat, xp)


def read_pads(pads: Pads, xpos, xquat, obj_pos, obj_quat, arrays: PartsByKind,
              config: TactileConfig | None = None) -> TactileFrame:
    """One world's tactile frame from body poses, in JAX: traceable, so it runs inside a jitted,
    vmapped MJX step (the RL environment's tactile observation). The same model as
    :func:`render_from_mujoco` (:func:`~dexfactory.tactile.render.depth_world`, then
    :func:`~dexfactory.tactile.render.summarize`), without its host round trip.

    Args:
      pads: :class:`Pads` of the model.
      xpos: (nbody, 3) body positions.
      xquat: (nbody, 4) wxyz body orientations.
      obj_pos: (3,) the object body's position.
      obj_quat: (4,) its orientation.
      arrays: the object's :class:`PartsByKind` (:func:`~dexfactory.tactile.geometry.object_arrays`).
      config: grid, threshold, stiffness, surface offset (default ``TactileConfig()``).

    Returns:
      A :class:`TactileFrame` of S sensors (no batch axis), JAX arrays.
    """
    import jax
    import jax.numpy as jnp

    config = config or TactileConfig()
    arrays = jax.tree.map(jnp.asarray, arrays)
    pos, quat = pad_frames(pads, jnp.asarray(xpos, jnp.float32), jnp.asarray(xquat, jnp.float32), jnp)
    size = jnp.asarray(pads.size, jnp.float32)
    depth = depth_world(pos, quat, size, jnp.asarray(pads.thickness, jnp.float32), jnp.asarray(obj_pos, jnp.float32),
                        jnp.asarray(obj_quat, jnp.float32), arrays, config.width, config.height,
                        config.surface_offset)
    return summarize(depth, size, config.contact_threshold, config.stiffness)


def pad_poses(model: mujoco.MjModel, data: mujoco.MjData, sensors) -> tuple[np.ndarray, np.ndarray]:
    """World pad frames (S,3), (S,4) wxyz of ``sensors`` from the current ``data``.

    Args:
      model: the compiled model.
      data: its data, kinematics computed.
      sensors: ``SensorSpec`` list.

    Returns:
      ``(pos (S, 3), quat (S, 4))``.
    """
    return pad_frames(model_pads(model, sensors), data.xpos, data.xquat)


class _ArraysCache:
    """Object arrays per (object, scale): converting hulls each 30 Hz frame would be wasteful."""

    def __init__(self, size: int = 16):
        self._size = size
        self._items: dict[tuple[int, float], tuple[object, PartsByKind]] = {}

    def get(self, obj, scale: float) -> PartsByKind:
        key = (id(obj), float(scale))
        hit = self._items.get(key)
        if hit is not None and hit[0] is obj:
            return hit[1]
        arrays = object_arrays(obj, scale)
        if len(self._items) >= self._size:
            self._items.pop(next(iter(self._items)))
        self._items[key] = (obj, arrays)
        return arrays


_CACHE = _ArraysCache()


def render_from_mujoco(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    hand,
    obj,
    scale: float = 1.0,
    config: TactileConfig | None = None,
    object_body: str = "object",
) -> TactileFrame:
    """One world's tactile frame (S = the hand's sensors): depth (S,H,W), force (S,), ...

    Reads the sensor bodies' and the object body's poses from ``data`` (call ``mj_forward``
    or ``mj_step`` first). Pad size and thickness come from ``hand.yaml``; grid, threshold and
    stiffness from ``config``. Results are numpy arrays.

    Args:
      model: the compiled model.
      data: its data, kinematics computed.
      hand: the ``Hand`` (its sensors).
      obj: the ``ObjectAsset``.
      scale: object scale.
      config: grid, threshold and stiffness (default ``TactileConfig()``).
      object_body: the object's body name.

    Returns:
      A numpy :class:`TactileFrame`.
    """
    config = config or TactileConfig()
    sensors = sensor_specs(hand)
    pos, quat = pad_poses(model, data, sensors)
    body = _body_id(model, object_body, f"object {getattr(obj, 'id', '')}")
    frame = render_batch(
        pos[None],
        quat[None],
        data.xpos[body][None],
        data.xquat[body][None],
        _CACHE.get(obj, scale),
        config,
        pad_size=np.stack([s.size for s in sensors]),
        thickness=np.array([s.thickness for s in sensors]),
    )
    return TactileFrame(*(np.asarray(a)[0] for a in frame))


def _pads_in_root_frame(hand, sensors, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pad frames (N,S,3), (N,S,4) relative to the hand root for joint vectors q (N, dof)."""
    model = hand.model()
    data = mujoco.MjData(model)
    root = _body_id(model, hand.config.root_body, f"hand {hand.name} root")
    joint_adr = [model.jnt_qposadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in hand.joint_names]
    pos = np.empty((len(q), len(sensors), 3))
    quat = np.empty((len(q), len(sensors), 4))
    root_inv = np.empty(4)
    for n, qn in enumerate(q):
        data.qpos[joint_adr] = qn
        mujoco.mj_kinematics(model, data)
        world_pos, world_quat = pad_poses(model, data, sensors)
        root_rot = data.xmat[root].reshape(3, 3)
        mujoco.mju_negQuat(root_inv, data.xquat[root])
        pos[n] = (world_pos - data.xpos[root]) @ root_rot
        for s in range(len(sensors)):
            mujoco.mju_mulQuat(quat[n, s], root_inv, world_quat[s])
    return pos, quat


def render_grasps(hand, obj, root_pos, root_quat, q, object_scale=1.0, config: TactileConfig | None = None) -> TactileFrame:
    """Tactile frames (N, S, ...) of N grasps stored in the object frame (object at the origin).

    ``root_pos`` (N,3), ``root_quat`` (N,4): hand root pose in the object frame; ``q`` (N,dof)
    the joint vector to render at (the squeeze pose for a grasp record); ``object_scale``
    scalar or (N,). Kinematics on the CPU (MuJoCo), the rendering in one batched JAX call.

    Args:
      hand: the ``Hand``.
      obj: the ``ObjectAsset``.
      root_pos: (N, 3) hand root positions, object frame.
      root_quat: (N, 4) wxyz.
      q: (N, dof) joints to render at.
      object_scale: scalar or (N,).
      config: grid, threshold and stiffness (default ``TactileConfig()``).

    Returns:
      A numpy :class:`TactileFrame` with a leading (N,) axis.
    """
    config = config or TactileConfig()
    sensors = sensor_specs(hand)
    q = np.atleast_2d(np.asarray(q, float))
    n = len(q)
    root_pos = np.broadcast_to(np.asarray(root_pos, float), (n, 3))
    root_quat = np.broadcast_to(np.asarray(root_quat, float), (n, 4))
    rel_pos, rel_quat = _pads_in_root_frame(hand, sensors, q)
    pad_pos = np.empty_like(rel_pos)
    pad_quat = np.empty_like(rel_quat)
    for i in range(n):
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, root_quat[i] / np.linalg.norm(root_quat[i]))
        pad_pos[i] = root_pos[i] + rel_pos[i] @ rot.reshape(3, 3).T
        for s in range(len(sensors)):
            mujoco.mju_mulQuat(pad_quat[i, s], root_quat[i] / np.linalg.norm(root_quat[i]), rel_quat[i, s])
    scales = np.broadcast_to(np.asarray(object_scale, float), (n,))
    if np.all(scales == scales[0]):
        arrays = _CACHE.get(obj, float(scales[0]))
    else:
        from dexfactory.tactile.geometry import stack_object_arrays

        arrays = stack_object_arrays([obj] * n, scales)
    frame = render_batch(
        pad_pos, pad_quat, np.zeros((n, 3)), np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)), arrays, config,
        pad_size=np.stack([s.size for s in sensors]), thickness=np.array([s.thickness for s in sensors]),
    )
    return frame.numpy()


def set_counts(objects) -> dict[str, int]:
    """Part counts of the largest object of a set, per group (``min_counts`` of
    :func:`~dexfactory.tactile.geometry.object_arrays`): padding every object of a job to them
    makes one tactile compile serve them all.

    Args:
      objects: the object assets.

    Returns:
      ``{group: count}`` as :func:`~dexfactory.tactile.geometry.group_counts`.
    """
    counts: dict[str, int] = {}
    for obj in objects:
        for key, v in group_counts(object_arrays(obj, 1.0)).items():
            counts[key] = max(counts.get(key, 0), v)
    return counts


def render_scene_grasps(scene, root_pos, root_quat, q, config: TactileConfig,
                        min_counts: dict[str, int] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Tactile depth and contact maps of N grasps on an assembled scene's object.

    The synthesis job's path: pad poses from the scene's own kinematics (the hand placed by
    :func:`~dexfactory.scene.assemble.place_hand`, object at the origin), rendered in padded
    batches of 64, 256 or slices of 1,024 rows, since each new batch size costs a compile and
    chunk sizes vary. :func:`render_grasps` renders the same maps from the hand model alone.

    Args:
      scene: the assembled scene (``scene.assemble``) of the hand and the object, any scale.
      root_pos: (N, 3) hand root positions, object frame.
      root_quat: (N, 4) wxyz.
      q: (N, dof) the joint vector to render at (a grasp record's squeeze pose: pads pressed in).
      config: the tactile grid, threshold and stiffness.
      min_counts: part counts to pad the object to (:func:`set_counts`), or None.

    Returns:
      ``(depth (N, S, H, W) float32, contact (N, S, H, W) bool)``, S = the hand's sensors.
    """
    sensors = sensor_specs(scene.hand)
    n = len(q)
    if n == 0:
        return (np.zeros((0, len(sensors), config.height, config.width), np.float32),
                np.zeros((0, len(sensors), config.height, config.width), bool))
    m = scene.model
    d = mujoco.MjData(m)
    pos = np.zeros((n, len(sensors), 3))
    quat = np.zeros((n, len(sensors), 4))
    for i in range(n):
        place_hand(scene, d, root_pos[i], root_quat[i], q[i])
        pos[i], quat[i] = pad_poses(m, d, sensors)
    obj = object_arrays(scene.obj, scene.scale, min_counts=min_counts)
    pad_size = np.stack([s.size for s in sensors])
    thickness = np.array([s.thickness for s in sensors])
    depth, contact = [], []
    for idx, keep in padded_batches(n, 64, 1024):
        rows = len(idx)
        frame = render_batch(pos[idx], quat[idx], np.zeros((rows, 3)), np.tile([1.0, 0, 0, 0], (rows, 1)), obj, config,
                             pad_size=pad_size, thickness=thickness)
        depth.append(np.asarray(frame.depth)[:keep])
        contact.append(np.asarray(frame.contact)[:keep])
    return np.concatenate(depth), np.concatenate(contact)
