"""One sim demonstration episode: a validated grasp rolled out as a tabletop pick on plain MuJoCo.

The scene is the lift test's (``validate.lift``): gravity on, the grasp turned palm-down, the
object resting on the table. Per episode the randomisation draw is applied to a copy of the
model (friction, object mass, actuator gains, joint damping, table height through
``sim.schedule.world_fields``, the same arrays the engines apply) and to the rendering (camera
poses, light intensity). Timeline (``EpisodeConfig``): approach from above with the fingers at
the pregrasp, pre-grasp descent to the grasp pose, grasp (pregrasp -> grasp -> squeeze), lift,
hold, place and release. Joint targets change at the control ticks (20 Hz, held in between,
as a 20 Hz controller does); the wrist (mocap root) moves every physics step, as an arm would.
Recorded: joint positions and actuator torques every ``joint_every`` steps (100 Hz), tactile pad
poses at 30 Hz (rendered in one batched call at the end), camera RGB + depth at the ticks.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import mujoco
import numpy as np

from dexfactory.data.align import interpolate_to, latest_at
from dexfactory.data.episodes import EpisodeData
from dexfactory.episodes.config import PHASES, EpisodeConfig
from dexfactory.errors import SimulationError
from dexfactory.randomize import WorldParams
from dexfactory.sim.schedule import world_fields
from dexfactory.tactile import object_arrays, render_batch, to_uint8
from dexfactory.tactile.mujoco_io import pad_poses, sensor_specs
from dexfactory.validate.disturbance import Grasps
from dexfactory.validate.lift import tabletop_placement

#: Depth beyond this (m) is background: stored as 0, "no reading", as RGB-D cameras report it.
MAX_DEPTH_M = 10.0
#: Base camera views: (lookat offset from the object's rest position, distance m, azimuth, elevation deg).
CAMERA_VIEWS = {
    "overview": ((0.0, 0.0, 0.06), 0.70, 135.0, -45.0),
    "overhead": ((0.0, 0.0, 0.0), 0.80, 90.0, -89.0),
    "wrist": ((0.0, 0.0, 0.0), 0.30, 180.0, -35.0),  # lookat follows the grasp zone under the palm
}


@dataclass
class CameraPose:
    """A free camera of one episode: nominal view plus that episode's pose noise."""

    name: str
    lookat: np.ndarray
    distance: float
    azimuth: float
    elevation: float

    def to_json(self) -> dict:
        return {"lookat": self.lookat.round(5).tolist(), "distance": self.distance,
                "azimuth": round(self.azimuth, 4), "elevation": round(self.elevation, 4)}


def camera_poses(config: EpisodeConfig, params: WorldParams, rest_pos: np.ndarray, rng: np.random.Generator
                 ) -> dict[str, CameraPose]:
    """Each camera's pose for one episode: the nominal view jittered by the draw's camera noise.

    ``camera_pos_noise`` (m) and ``camera_rot_noise_deg`` are standard deviations (one value per
    world in the draw); the jitter is drawn once per episode (a mounted camera does not shake).
    """
    pos_std = float(params.camera_pos_noise[0])
    rot_std = float(params.camera_rot_noise_deg[0])
    out = {}
    for name in config.cameras:
        offset, distance, azimuth, elevation = CAMERA_VIEWS[name]
        lookat = np.asarray(offset, float) + (rest_pos if name != "wrist" else 0.0) + rng.normal(0.0, pos_std, 3)
        out[name] = CameraPose(name, lookat, distance, azimuth + rng.normal(0.0, rot_std),
                               float(np.clip(elevation + rng.normal(0.0, rot_std), -89.9, 89.9)))
    return out


def _piecewise(t: float, knots: list[tuple[float, np.ndarray]]) -> np.ndarray:
    """Linear interpolation between (time, value) knots; constant outside."""
    if t <= knots[0][0]:
        return knots[0][1]
    for (t0, v0), (t1, v1) in zip(knots, knots[1:]):
        if t <= t1:
            a = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
            return v0 + a * (v1 - v0)
    return knots[-1][1]


def episode_targets(config: EpisodeConfig, grasp: Grasps, mocap_grasp: np.ndarray):
    """Joint-target and wrist knots of the episode: ``(q_knots, mocap_knots)``, each [(t, value)]."""
    b = config.phase_bounds()
    pre, g, sq = grasp.pregrasp_q[0], grasp.grasp_q[0], grasp.squeeze_q[0]
    up = np.array([0.0, 0.0, 1.0])
    t_grasp = b["grasp"][0] + config.grasp_s
    t_lowered = b["place"][0] + config.place_s
    q_knots = [(0.0, pre), (b["grasp"][0], pre), (t_grasp, g), (b["grasp"][1], sq), (t_lowered, sq),
               (b["place"][1], pre)]
    top = mocap_grasp + up * (config.pregrasp_height + config.approach_height)
    m_knots = [(0.0, top), (b["approach"][1], mocap_grasp + up * config.pregrasp_height),
               (b["pregrasp"][1], mocap_grasp), (b["lift"][0], mocap_grasp),
               (b["lift"][1], mocap_grasp + up * config.lift_height), (b["hold"][1], mocap_grasp + up * config.lift_height),
               (t_lowered, mocap_grasp)]
    return q_knots, m_knots


def apply_world_params(scene, params: WorldParams) -> mujoco.MjModel:
    """A copy of ``scene.model`` with one world's physics draw applied (the engines' own arrays)."""
    model = copy.deepcopy(scene.model)
    for name, values in world_fields(scene, params).items():
        getattr(model, name)[...] = values[0]
    return model


def _visual_setup(scene, model: mujoco.MjModel, light_intensity: float, width: int, height: int) -> mujoco.MjvOption:
    """Make the table and object visible to cameras, scale the lights, size the offscreen buffer."""
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "table")
    shown = list(scene.object_geoms) + ([table] if table >= 0 else [])
    model.geom_group[shown] = 0  # colliders live in group 3, hidden like the hand's colliders
    model.geom_rgba[scene.object_geoms] = (0.85, 0.35, 0.2, 1.0)
    model.light_diffuse[:] = model.light_diffuse * light_intensity
    model.vis.headlight.ambient[:] = 0.3
    model.vis.headlight.diffuse[:] = 0.45 * light_intensity
    opt = mujoco.MjvOption()
    hand_geoms = np.isin(model.geom_bodyid, scene.hand_bodies)
    if not np.any(hand_geoms & (model.geom_group == 1)):  # a hand without visual geoms: show its colliders
        opt.geomgroup[3] = 1
    return opt


class FrameRenderer:
    """Headless RGB + depth of free cameras: one GL context and one upload of a scene's meshes.

    Built once per scene and reused across its episodes (``mujoco.Renderer`` binds one model,
    and every episode renders its own randomised copy of the scene's model): the episode's model
    goes to ``mjv_updateScene`` per frame. One scene update feeds both passes: RGB, then depth in
    ``mujoco.Renderer``'s segmentation pass (flat colours, no multisample depth blending at
    silhouettes; a depth read off the RGB pass would put flying pixels at every edge).
    """

    def __init__(self, model: mujoco.MjModel, width: int, height: int):
        self.width, self.height = width, height
        try:
            self._gl = mujoco.GLContext(width, height)
            self._gl.make_current()
            self._con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150.value)
        except Exception as exc:  # noqa: BLE001 - no GL context: one clear message
            raise SimulationError(f"cannot render headless ({exc}); install EGL or OSMesa (libegl1 / libosmesa6) "
                                  "and set MUJOCO_GL=egl or MUJOCO_GL=osmesa") from exc
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN.value, self._con)
        self._con.readDepthMap = mujoco.mjtDepthMap.mjDEPTH_ZEROFAR  # reversed Z, as mujoco.Renderer reads it
        self._scene = mujoco.MjvScene(model, maxgeom=10000)
        # shadows and reflections cost several times the frame on a software GL
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        self._scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._rgb = np.empty((height, width, 3), np.uint8)
        self._depth = np.empty((height, width), np.float32)

    def render(self, model, data, cam: mujoco.MjvCamera, opt: mujoco.MjvOption, rgb_out: np.ndarray,
               depth_out: np.ndarray | None) -> None:
        """Render ``data`` of ``model`` from ``cam`` into ``rgb_out`` (H, W, 3) and ``depth_out`` (H, W) uint16 mm."""
        self._gl.make_current()
        mujoco.mjv_updateScene(model, data, opt, None, cam, mujoco.mjtCatBit.mjCAT_ALL.value, self._scene)
        mujoco.mjr_render(self._rect, self._scene, self._con)
        mujoco.mjr_readPixels(self._rgb, None, self._rect, self._con)
        rgb_out[:] = self._rgb[::-1]  # GL rows run bottom-up
        if depth_out is not None:
            flags = self._scene.flags
            flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = 1
            try:
                mujoco.mjr_render(self._rect, self._scene, self._con)
                mujoco.mjr_readPixels(None, self._depth, self._rect, self._con)
            finally:
                flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = 0
            depth_out[:] = depth_mm(self._depth[::-1], model)

    def close(self) -> None:
        if self._con is not None:
            self._gl.make_current()
            self._con.free()
            self._gl.free()
        self._con = None


def depth_mm(buffer: np.ndarray, model: mujoco.MjModel) -> np.ndarray:
    """Reversed-Z depth buffer values -> uint16 mm, 0 beyond ``MAX_DEPTH_M`` (no reading).

    The metric conversion is ``mujoco.Renderer``'s (float32 planes, float64 division, float32
    result), so frames match its depth rendering.
    """
    extent = model.stat.extent
    znear, zfar = np.float32(model.vis.map.znear * extent), np.float32(model.vis.map.zfar * extent)
    c_coef = -(zfar + znear) / (zfar - znear)
    d_coef = -(np.float32(2) * zfar * znear) / (zfar - znear)
    c_coef = np.float32(-0.5) * c_coef - np.float32(0.5)
    d_coef = np.float32(-0.5) * d_coef
    d = (d_coef / (buffer.astype(np.float64) + c_coef)).astype(np.float32)
    return np.where(d < MAX_DEPTH_M, np.clip(np.rint(d * 1000.0), 0, 65535), 0).astype(np.uint16)


class _Cameras:
    """Every camera of one episode through a (shared) :class:`FrameRenderer`."""

    def __init__(self, renderer: FrameRenderer, model, poses: dict[str, CameraPose], opt, depth: bool):
        self.renderer, self.model, self.poses, self.opt, self.depth = renderer, model, poses, opt, depth
        self.cam = mujoco.MjvCamera()
        self.cam.type = mujoco.mjtCamera.mjCAMERA_FREE

    def capture(self, data, grasp_zone: np.ndarray, images: dict, depth: dict, k: int) -> None:
        """Write frame ``k`` of every camera into ``images[c][k]`` (and ``depth[c][k]``)."""
        for name, pose in self.poses.items():
            self.cam.lookat[:] = pose.lookat + (grasp_zone if name == "wrist" else 0.0)
            self.cam.distance, self.cam.azimuth, self.cam.elevation = pose.distance, pose.azimuth, pose.elevation
            self.renderer.render(self.model, data, self.cam, self.opt, images[name][k],
                                 depth[name][k] if self.depth else None)


def roll_episode(scene, grasp: Grasps, params: WorldParams, config: EpisodeConfig, rng: np.random.Generator,
                 metadata: dict | None = None, *, renderer: FrameRenderer | None = None,
                 tactile_counts: dict[str, int] | None = None) -> EpisodeData:
    """Roll out one episode of ``grasp`` on ``scene`` (built at the grasp's scale) under ``params``.

    Args:
      scene: the tabletop scene (``validate.lift.tabletop_scene``) of the grasp's object and scale.
      grasp: one grasp (object frame).
      params: a one-world randomisation draw.
      config: timeline, rates, cameras, success rule.
      rng: the episode's generator (camera jitter).
      metadata: extra metadata merged into the episode's.
      renderer: a :class:`FrameRenderer` of ``scene`` at the config's image size, reused across
        episodes (default: one made and closed here).
      tactile_counts: ``object_arrays`` ``min_counts`` (e.g. the largest over the job's objects) so
        that the tactile renderer compiles once for all objects; padding does not change a frame.

    Returns:
      The episode on the control timeline (joint values in radians), with ``metadata["success"]``:
      the object stayed within ``lift_tolerance`` of the lift target for all of the hold.
    """
    hand, obj = scene.hand, scene.obj
    model = apply_world_params(scene, params)
    data = mujoco.MjData(model)
    mujoco.mj_setConst(model, data)  # body masses changed: subtree masses, inverse weights (uses data as scratch)
    place = tabletop_placement(hand, obj, grasp, scene.scale, table_height=params.table_height[0])
    obj_pos, obj_quat = place.obj_pos[0], place.obj_quat[0]
    mocap_grasp, mocap_quat = place.mocap_pos[0, 0], place.mocap_quat[0, 0]
    q_knots, m_knots = episode_targets(config, grasp, mocap_grasp)
    qpos = scene.initial_qpos(grasp.pregrasp_q, obj_pos, obj_quat, root_pos=m_knots[0][1], root_quat=mocap_quat)[0]
    data.qpos[:] = qpos
    data.mocap_pos[scene.mocap_id] = m_knots[0][1]
    data.mocap_quat[scene.mocap_id] = mocap_quat
    act = scene.actuator_ids
    data.ctrl[act] = grasp.pregrasp_q[0]
    mujoco.mj_forward(model, data)

    opt = _visual_setup(scene, model, float(params.light_intensity[0]), config.width, config.height)
    poses = camera_poses(config, params, obj_pos, rng)
    if renderer is not None and (renderer.width, renderer.height) != (config.width, config.height):
        raise SimulationError(f"renderer is {renderer.width}x{renderer.height}, the episode config "
                              f"{config.width}x{config.height}: pass a FrameRenderer of the config's size")
    own_renderer = renderer is None and bool(config.cameras)
    if own_renderer:
        renderer = FrameRenderer(model, config.width, config.height)
    cameras = _Cameras(renderer, model, poses, opt, config.depth) if config.cameras else None
    sensors = sensor_specs(hand)
    palm_pos = np.asarray(hand.config.palm_frame.pos, float)
    palm_rot = np.zeros(9)
    mujoco.mju_quat2Mat(palm_rot, np.asarray(hand.config.palm_frame.quat, float))
    palm_normal = palm_rot.reshape(3, 3)[:, 2]
    root_body = scene.hand_bodies[0]
    a = scene.object_qpos_adr

    T, sub, dt = config.n_steps, config.substeps, model.opt.timestep
    ticks = np.arange(T) / config.control_hz
    bounds = config.phase_bounds()
    phase_of = np.array([next(i for i, p in enumerate(PHASES) if t < bounds[p][1] - 1e-9) for t in ticks], np.int8)
    joint_t, joint_q, joint_tau = [], [], []
    tac_t, tac_pos, tac_quat, tac_obj_pos, tac_obj_quat = [], [], [], [], []
    images = {c: np.empty((T, config.height, config.width, 3), np.uint8) for c in config.cameras}
    depth = {c: np.empty((T, config.height, config.width), np.uint16) for c in config.cameras} if config.depth else {}
    actions = np.zeros((T, hand.dof))
    object_pose = np.zeros((T, 7))
    root_pos = np.zeros((T, 3))
    next_tactile = 0.0
    try:
        for k in range(T):
            object_pose[k] = data.qpos[a : a + 7]
            root_pos[k] = data.mocap_pos[scene.mocap_id]
            if cameras is not None:
                rot = data.xmat[root_body].reshape(3, 3)
                zone = data.xpos[root_body] + rot @ (palm_pos + 0.06 * palm_normal)
                cameras.capture(data, zone, images, depth, k)
            actions[k] = _piecewise(ticks[k], q_knots)
            data.ctrl[act] = actions[k]
            for s in range(sub):
                step = k * sub + s
                t = step * dt
                if step % config.joint_every == 0:
                    joint_t.append(t)
                    joint_q.append(data.qpos[scene.hand_qpos_adr].copy())
                    joint_tau.append(data.actuator_force[act].copy())
                if t >= next_tactile - 1e-9:
                    p, q = pad_poses(model, data, sensors)
                    tac_t.append(t), tac_pos.append(p), tac_quat.append(q)
                    tac_obj_pos.append(data.xpos[scene.object_body].copy())
                    tac_obj_quat.append(data.xquat[scene.object_body].copy())
                    next_tactile += 1.0 / config.tactile_hz
                data.mocap_pos[scene.mocap_id] = _piecewise(t + dt, m_knots)
                mujoco.mj_step(model, data)
            if not np.all(np.isfinite(data.qpos)):
                raise SimulationError(f"object {obj.id} (scale {scene.scale:.3f}): physics diverged at t = "
                                      f"{(k + 1) / config.control_hz:.2f} s (non-finite state)")
    finally:
        if own_renderer:
            renderer.close()

    # Success: the object within lift_tolerance of its lift target over the whole hold.
    rise = object_pose[:, 2] - obj_pos[2]
    hold = phase_of == PHASES.index("hold")
    held = bool(np.all(rise[hold] >= config.lift_height - config.lift_tolerance))

    frame = render_batch(np.stack(tac_pos), np.stack(tac_quat), np.stack(tac_obj_pos), np.stack(tac_obj_quat),
                         object_arrays(obj, scene.scale, min_counts=tactile_counts), config.tactile,
                         pad_size=np.stack([s.size for s in sensors]), thickness=np.array([s.thickness for s in sensors]))
    tac_depth = np.asarray(frame.depth)  # (F, S, H, W)
    tac_t = np.asarray(tac_t)
    tactile = {s.finger: latest_at(ticks, tac_t, to_uint8(tac_depth[:, i], config.tactile)) for i, s in enumerate(sensors)}
    jt = np.asarray(joint_t)
    meta = {
        "source": "sim", "practice": False, "operator_id": "sim", "success": held, "hand": hand.name,
        "object_id": obj.id, "object_category": obj.category, "object_scale": scene.scale,
        "lift_height_m": float(rise[hold].min()) if hold.any() else 0.0, "lift_target_m": config.lift_height,
        "hold_s": config.hold_s, "control_hz": config.control_hz, "phases": list(PHASES),
        "phase_bounds_s": {p: list(v) for p, v in bounds.items()},
        "fingers": [s.finger for s in sensors],
        "rates_hz": {"control": config.control_hz, "joint_state": config.joint_hz, "tactile": config.tactile_hz,
                     "camera": config.control_hz if config.cameras else None, "physics": 1.0 / dt},
        "cameras": {c: {**poses[c].to_json(), "width": config.width, "height": config.height} for c in config.cameras},
        # the draw as applied: the object scale is the grasp's own (object_scale above), not re-drawn
        "randomization": {k: float(v[0]) for k, v in params.recorded().items()},
        **(metadata or {}),
    }
    return EpisodeData(
        timestamps=ticks,
        joint_positions=interpolate_to(ticks, jt, np.asarray(joint_q)),
        joint_torques=interpolate_to(ticks, jt, np.asarray(joint_tau)),
        actions=actions,
        metadata=meta,
        images=images,
        depth=depth,
        tactile=tactile,
        extras={
            "phase": phase_of,
            "object_pose": object_pose.astype(np.float32),
            "root_pos": root_pos.astype(np.float32),
            "tactile_force": latest_at(ticks, tac_t, np.asarray(frame.force)).astype(np.float32),
            "raw/joint_t": jt,
            "raw/joint_position": np.asarray(joint_q, np.float32),
            "raw/joint_torque": np.asarray(joint_tau, np.float32),
            "raw/tactile_t": tac_t,
        },
    )
