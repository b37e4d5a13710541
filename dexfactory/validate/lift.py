"""The tabletop lift test: the second physical test of the protocol.

Gravity on, a table top at z = 0 (raised by a draw's ``table_height``). The grasp (hand root
pose in the object frame) is turned as a whole so the palm faces down, and the object rests on
the table in that orientation with
its lowest point on the table top: every grasp is approached from above, as a tabletop pick
would be, whatever side of the object it holds. The hand closes
(pregrasp -> grasp -> squeeze, 0.4 s each), lifts 10 cm in 1 s by moving its mocap root, and
holds for 1 s. Success: the object ends within 5 cm / 15° of where the hand carried it
(its pose relative to the hand barely changed) and above the table.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexfactory.randomize import WorldParams, nominal
from dexfactory.scene.assemble import assemble
from dexfactory.scene.frames import angle_between_deg, quat_between, quat_mul, rotate
from dexfactory.sim import Phase, Schedule, State, make_backend
from dexfactory.protocol import ValidationProtocol
from dexfactory.validate.disturbance import Grasps


@dataclass
class LiftResult:
    success: np.ndarray  # (N,) bool
    lift_height: np.ndarray  # (N,) m the object rose
    slip: np.ndarray  # (N,) m change of the object position relative to the hand
    rot_deg: np.ndarray  # (N,) rotation of the object relative to its start


@dataclass
class TabletopPlacement:
    """Where a tabletop pick starts: the object resting on the table, the hand root (mocap) at the grasp."""

    obj_pos: np.ndarray  # (N, 3)
    obj_quat: np.ndarray  # (N, 4) wxyz
    mocap_pos: np.ndarray  # (N, 1, 3)
    mocap_quat: np.ndarray  # (N, 1, 4)


def tabletop_physics(protocol: ValidationProtocol | None = None, **overrides):
    """The protocol's physics with gravity on (the lift test and sim episodes); ``overrides`` replace fields."""
    protocol = protocol or ValidationProtocol()
    return protocol.effective_physics().model_copy(update={"gravity": (0.0, 0.0, -9.81), **overrides})


def tabletop_scene(hand, obj, scale: float, physics):
    """The lift test's scene: ``hand`` and ``obj`` at ``scale`` over a table whose top is at z = 0."""
    return assemble(hand, obj, scale=float(scale), table=True, physics=physics)


def tabletop_placement(hand, obj, grasps: Grasps, scale: float, table_height=0.0) -> TabletopPlacement:
    """Turn each grasp palm-down and rest the object on the table in that orientation.

    Args:
      hand: the hand (its palm frame gives the palm normal).
      obj: the object asset.
      grasps: grasps in the object frame, all at ``scale``.
      scale: the object scale (its lowest point touches the table top).
      table_height: m the table top is raised (``WorldParams.table_height``, scalar or one per grasp).

    Returns:
      Object poses and the matching hand root (mocap) poses, one row per grasp.
    """
    verts = np.asarray(obj.trimesh(scale=float(scale)).vertices)
    palm_axis = np.array(hand.config.palm_frame.quat)
    n = len(grasps)
    table_z = np.broadcast_to(np.asarray(table_height, float), (n,))
    out = TabletopPlacement(np.zeros((n, 3)), np.zeros((n, 4)), np.zeros((n, 1, 3)), np.zeros((n, 1, 4)))
    for i in range(n):
        # World rotation turning the palm normal (object frame) to point down.
        normal = rotate(quat_mul(grasps.root_quat[i], palm_axis), np.array([0.0, 0.0, 1.0]))
        turn = quat_between(normal, np.array([0.0, 0.0, -1.0]))
        z_low = rotate(turn, verts)[:, 2].min()
        out.obj_quat[i] = turn
        out.obj_pos[i] = [0.0, 0.0, -z_low + 1e-4]
        out.mocap_pos[i, 0] = out.obj_pos[i] + rotate(turn, grasps.root_pos[i])
        out.mocap_quat[i, 0] = quat_mul(turn, grasps.root_quat[i])
    out.obj_pos[:, 2] += table_z
    out.mocap_pos[:, 0, 2] += table_z
    return out


def lift_test(
    hand,
    obj,
    grasps: Grasps,
    *,
    engine="cpu",
    params: WorldParams | None = None,
    protocol: ValidationProtocol | None = None,
    lift: float = 0.10,
    lift_steps: int = 250,
    hold_steps: int = 250,
) -> LiftResult:
    """Run the lift test for every grasp (one world each, nominal physics unless ``params``).

    Args:
      hand: the ``Hand``.
      obj: the ``ObjectAsset`` (at its own mass).
      grasps: N grasps in the object frame.
      engine: an engine name or a :class:`dexfactory.sim.Backend`.
      params: per-world physics (N rows; default the protocol's nominal).
      protocol: the protocol (its physics, gravity turned on).
      lift: m the hand rises.
      lift_steps: steps of the lift.
      hold_steps: steps of the hold.

    Returns:
      A :class:`LiftResult`.
    """
    protocol = protocol or ValidationProtocol()
    backend = make_backend(engine) if isinstance(engine, str) else engine
    physics = tabletop_physics(protocol)
    n = len(grasps)
    success = np.zeros(n, dtype=bool)
    height = np.zeros(n)
    slip = np.zeros(n)
    rot = np.zeros(n)
    for scale in np.unique(grasps.object_scale):
        idx = np.flatnonzero(grasps.object_scale == scale)
        g = grasps.take(idx)
        scene = tabletop_scene(hand, obj, scale, physics)
        p = nominal(len(idx), friction=physics.friction[0], object_mass=obj.mass) if params is None else params.take(idx)
        place = tabletop_placement(hand, obj, g, scale, table_height=p.table_height)  # the draw moves the table
        obj_pos, obj_quat, mocap_pos, mocap_quat = place.obj_pos, place.obj_quat, place.mocap_pos, place.mocap_quat
        qpos = scene.initial_qpos(g.pregrasp_q, obj_pos, obj_quat, root_pos=mocap_pos[:, 0], root_quat=mocap_quat[:, 0])
        a = scene.object_qpos_adr
        state = State.initial(scene.model, qpos, ctrl=g.pregrasp_q, mocap_pos=mocap_pos, mocap_quat=mocap_quat)
        sched = Schedule(
            (
                Phase("grasp", protocol.grasp_steps, ctrl=g.grasp_q),
                Phase("squeeze", protocol.squeeze_steps, ctrl=g.squeeze_q),
                Phase("lift", lift_steps, mocap_pos=mocap_pos + np.array([0.0, 0.0, lift])),
                Phase("hold", hold_steps),
            )
        )
        r = backend.run(scene, sched, state, p, record=("qpos",))
        q_end = r.final.qpos
        rise = q_end[:, a + 2] - obj_pos[:, 2]
        # Object relative to the hand: it should have moved with the mocap root by `lift`.
        slip_i = np.linalg.norm(q_end[:, a : a + 3] - (obj_pos + np.array([0.0, 0.0, lift])), axis=1)
        rot_i = angle_between_deg(q_end[:, a + 3 : a + 7], obj_quat)
        ok = protocol.holds(slip_i, rot_i) & ~r.diverged
        success[idx], height[idx], slip[idx], rot[idx] = ok, rise, slip_i, rot_i
    return LiftResult(success=success, lift_height=height, slip=slip, rot_deg=rot)
