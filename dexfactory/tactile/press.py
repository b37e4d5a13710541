"""Press an object into one fingertip pad: the pose, and a real assembled MuJoCo scene.

Used by ``dexfactory tactile show --press`` and by the scene tests: the object is placed so
that, along the pad normal through the pad centre, its surface lies ``depth`` below the pad.
"""

from __future__ import annotations

import mujoco
import numpy as np

from dexfactory.errors import AssetError, DexfactoryError
from dexfactory.scene.frames import quat_to_mat
from dexfactory.tactile.geometry import entry_distance, object_arrays
from dexfactory.tactile.mujoco_io import pad_poses, sensor_specs


def press_pose(pad_pos, pad_quat, obj, depth: float, *, scale: float = 1.0, obj_quat=(1.0, 0.0, 0.0, 0.0),
               offset=(0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """World pose (pos, quat) of ``obj`` pressed ``depth`` m into the pad at ``pad_pos/pad_quat``.

    The pad normal line through the pad point ``offset`` (pad x, y) passes through the centre
    of the object's bounding box; ``depth < 0`` leaves a gap of ``-depth``.

    Args:
      pad_pos: (3,) pad centre, world frame.
      pad_quat: (4,) wxyz pad orientation.
      obj: the ``ObjectAsset``.
      depth: m of indentation (negative: a gap).
      scale: object scale.
      obj_quat: (4,) object orientation relative to the pad.
      offset: (2,) pad-frame point the press aims at, m.

    Returns:
      ``(pos (3,), quat (4,))`` of the object.
    """
    pad_rot = quat_to_mat(pad_quat)
    obj_quat = np.asarray(obj_quat, float) / np.linalg.norm(obj_quat)
    obj_rot = quat_to_mat(obj_quat)
    normal = pad_rot[:, 2]
    arrays = object_arrays(obj, scale)
    bounds = obj.bounds(scale) if hasattr(obj, "bounds") else None
    centre = np.zeros(3) if bounds is None else np.asarray(bounds, float).reshape(2, 3).mean(axis=0)
    u_obj = obj_rot.T @ normal
    entry = entry_distance(arrays, centre[None], u_obj)[0]
    if not np.isfinite(entry):
        raise AssetError(f"object {getattr(obj, 'id', '?')}: no surface along the pad normal through its centre")
    contact_point = np.asarray(pad_pos, float) + pad_rot[:, :2] @ np.asarray(offset, float) - depth * normal
    obj_pos = contact_point - obj_rot @ (centre + entry * u_obj)
    return obj_pos, obj_quat


def press_scene(hand, obj, finger: str, depth: float, *, q=None, scale: float = 1.0,
                obj_quat=(1.0, 0.0, 0.0, 0.0), offset=(0.0, 0.0)):
    """An assembled scene (``scene.assemble``) with ``obj`` pressed into ``finger``'s pad.

    ``q`` (dof,) hand joints (default: mid-range of the safe limits). Returns (scene, data)
    with kinematics computed (``mj_forward``); nothing is stepped.

    Args:
      hand: the ``Hand``.
      obj: the ``ObjectAsset``.
      finger: the finger whose pad is pressed.
      depth: m of indentation (negative: a gap).
      q: (dof,) hand joints.
      scale: object scale.
      obj_quat: object orientation relative to the pad.
      offset: pad-frame aim point, m.

    Returns:
      ``(scene, data)``.
    """
    from dexfactory.scene.assemble import assemble  # local: scene is a sibling package

    sensors = sensor_specs(hand)
    fingers = [s.finger for s in sensors]
    if finger not in fingers:
        raise DexfactoryError(f"hand {hand.name}: finger {finger!r} has no tactile sensor; choose one of {fingers}")
    q = (hand.safe_lower + hand.safe_upper) / 2 if q is None else np.asarray(q, float)
    if q.shape != (hand.dof,):
        raise DexfactoryError(f"hand {hand.name}: q must have {hand.dof} joint values, got shape {q.shape}")
    scene = assemble(hand, obj, scale=scale)
    data = mujoco.MjData(scene.model)
    data.qpos[:] = scene.initial_qpos(q)[0]
    mujoco.mj_forward(scene.model, data)
    pos, quat = pad_poses(scene.model, data, sensors)
    i = fingers.index(finger)
    obj_pos, obj_quat = press_pose(pos[i], quat[i], obj, depth, scale=scale, obj_quat=obj_quat, offset=offset)
    data.qpos[:] = scene.initial_qpos(q, obj_pos, obj_quat)[0]
    mujoco.mj_forward(scene.model, data)
    return scene, data
