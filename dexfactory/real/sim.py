"""The simulated stand-in: a MuJoCo (CPU, ``mujoco.MjData``) twin of a hand station.

:class:`SimRig` steps one hand + object + table scene whose physics and sensors differ from
nominal by a :class:`RealityProfile` (friction, actuator gains, damping, object mass, command
latency, encoder noise, camera noise, tactile blur/noise/dropout), and exposes it through the
same :class:`HandDriver`, :class:`Camera` and :class:`TactileSensor` protocols as the real
adapters. Sensors sample at their own rates on the simulation clock. Faults can be injected
(a driver that stops answering, a tactile stream that drops out) to test the recorder and QA.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.ndimage import gaussian_filter

from dexfactory.errors import SimulationError
from dexfactory.real.interfaces import DriverTimeout, HardwareError, ImageFrame, JointState, TactileReading
from dexfactory.real.profiles import HardwareProfile, RealityProfile
from dexfactory.real.safety import SafetyLimits, clamp_wrist

GRAVITY = (0.0, 0.0, -9.81)


def render_tactile(model, data, hand, obj, scale, config):
    """The one call the sim DIGIT makes into the tactile renderer (swap here to change renderer)."""
    from dexfactory.tactile import render_from_mujoco  # noqa: PLC0415 - JAX renderer, loaded on first use

    return render_from_mujoco(model, data, hand, obj, scale, config)


def reality_world_params(reality: RealityProfile, base=None):
    """The profile's physics as one world of :class:`WorldParams` (scales of the protocol's nominal values).

    Args:
      reality: the stand-in's reality profile.
      base: the nominal physics (``PhysicsOptions``; the validation protocol's by default).

    Returns:
      A one-world ``WorldParams``, the same type the engines' randomised worlds use.
    """
    from dexfactory.randomize.presets import nominal  # noqa: PLC0415
    from dexfactory.scene.assemble import PhysicsOptions  # noqa: PLC0415

    base = base or PhysicsOptions()
    w = nominal(1, friction=base.friction[0] * reality.friction_scale,
                object_mass=base.object_mass * reality.object_mass_scale)
    return type(w)(**{**w.as_dict(), "actuator_gain": np.array([reality.actuator_gain_scale]),
                      "joint_damping": np.array([reality.joint_damping_scale])})


def apply_world(scene, params) -> None:
    """Write world 0 of ``params`` into ``scene.model`` through ``sim.world_fields`` (the engines' path)."""
    from dexfactory.sim import world_fields  # noqa: PLC0415

    m = scene.model
    for name, values in world_fields(scene, params).items():
        getattr(m, name)[:] = values[0]
    # derived constants (subtree masses, inverse weights) follow the new masses, as the cpu engine's set_const
    d = mujoco.MjData(m)
    mujoco.mj_setConst(m, d)


class OffscreenRenderer:
    """Headless RGB rendering through an EGL (then OSMesa) context created here.

    ``mujoco.Renderer`` picks its GL backend from ``MUJOCO_GL`` at *import* time, which a library
    cannot control; creating the context directly works whatever the variable says.
    """

    backend: str | None = None

    def __init__(self, model: mujoco.MjModel, width: int, height: int):
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        model.vis.quality.offsamples = 0      # no multisampling: thumbnails, software GL
        self._ctx = None
        errors = []
        for backend in ("egl", "osmesa"):
            try:
                module = __import__(f"mujoco.{backend}", fromlist=["GLContext"])
                self._ctx = module.GLContext(width, height)
                self._ctx.make_current()
                self._con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
                OffscreenRenderer.backend = backend
                break
            except Exception as exc:  # noqa: BLE001 - any backend failure means: try the next
                errors.append(f"{backend}: {exc}")
                self._ctx = None
        if self._ctx is None:
            raise HardwareError("sim cameras: no headless OpenGL (" + "; ".join(errors) + "); "
                                "apt-get install libegl1 (or libosmesa6), or run with cameras disabled")
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
        self._scene = mujoco.MjvScene(model, 2000)
        # shadows and reflections cost ~10x the frame on a software (llvmpipe) GL; thumbnails need neither
        self._scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        self._scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        self._opt = mujoco.MjvOption()
        self._opt.geomgroup[:] = 1            # show colliders (group 3) too: some hands have no visuals
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._buf = np.zeros((height, width, 3), np.uint8)

    def render(self, model, data, camera: mujoco.MjvCamera) -> np.ndarray:
        self._ctx.make_current()
        mujoco.mjv_updateScene(model, data, self._opt, None, camera, mujoco.mjtCatBit.mjCAT_ALL, self._scene)
        mujoco.mjr_render(self._rect, self._scene, self._con)
        mujoco.mjr_readPixels(self._buf, None, self._rect, self._con)
        return np.flipud(self._buf).copy()

    def close(self):
        if self._ctx is not None:
            self._ctx.free()
            self._ctx = None


@dataclass
class _Clock:
    period: float
    next_t: float = 0.0

    def due(self, t: float) -> bool:
        if t + 1e-9 >= self.next_t:
            self.next_t += self.period
            if self.next_t < t:                # never fall behind more than one period
                self.next_t = t + self.period
            return True
        return False


class SimRig:
    """One simulated station: hand (mocap-rooted) + object on a table (or in a fixture), stepped on the CPU."""

    def __init__(self, hand, obj, profile: HardwareProfile, reality: RealityProfile, *, scale: float = 1.0,
                 cameras: bool = True, tactile: bool = True, tactile_config=None, timestep: float = 0.004,
                 table: bool = True):
        from dexfactory.scene.assemble import PhysicsOptions, assemble  # noqa: PLC0415

        self.hand, self.obj, self.scale = hand, obj, scale
        self.profile, self.reality = profile, reality
        base = PhysicsOptions()
        physics = PhysicsOptions(timestep=timestep, gravity=GRAVITY)
        # the hand models' servo gains follow the DexGraspBench 0.1 kg-object convention, so the
        # twin's objects weigh the protocol mass (x the reality scale), not their catalogue mass
        self.scene = assemble(hand, obj, scale=scale, table=table, physics=physics, object_mass=base.object_mass)
        m = self.model = self.scene.model
        # the reality profile reaches the model the way a randomised world reaches an engine's batch
        self.world = reality_world_params(reality, base)
        apply_world(self.scene, self.world)
        self.data = mujoco.MjData(m)
        root = m.body(hand.config.root_body).id
        self._hand_bodies = np.flatnonzero(m.body_rootid == m.body_rootid[root])
        self.rng = np.random.default_rng(reality.seed)
        self.limits = SafetyLimits.from_profile(profile, hand.lower, hand.upper)
        self._finger_of_body = {}
        for finger, bodies in hand.contact_groups().items():
            for b in bodies:
                self._finger_of_body[m.body(b).id] = finger
        self.fingers = tuple(hand.fingers)
        self._object_geoms = set(int(g) for g in self.scene.object_geoms)
        lo, hi = obj.bounds(scale)
        # on the table the object rests on it; without one a fixture holds it at the workspace centre
        self.object_rest = (np.array([0.0, 0.0, -lo[2] + 1e-3]) if table
                            else np.asarray(profile.workspace.center, float).copy())
        self.tactile_config = tactile_config
        self.cameras = {c.name: SimCamera(self, c.name, c.width, c.height, c.fps) for c in profile.cameras} if cameras else {}
        fingers_with_pad = [s.finger for s in hand.tactile_sensors]
        self.tactile = ({f: SimTactile(self, f, profile.tactile.fps) for f in profile.tactile.fingers if f in fingers_with_pad}
                        if tactile else {})
        self._sensor_index = {s.finger: i for i, s in enumerate(hand.tactile_sensors)}
        self.driver = SimHand(self)
        self._renderer = None
        self._tactile_t: float | None = None           # time of the shared all-pad tactile render
        self._tactile_frame = None
        self.fail_after: float | None = None            # injected fault: driver stops answering
        self.reset()

    # ------------------------------------------------------------- episode control
    def reset(self, q0: np.ndarray | None = None, wrist_pos=(0.0, 0.0, 0.3), wrist_quat=(0.0, 1.0, 0.0, 0.0)) -> None:
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        q0 = np.clip(np.zeros(self.hand.dof) if q0 is None else q0, self.hand.safe_lower, self.hand.safe_upper)
        d.ctrl[self.scene.actuator_ids] = q0
        self._q0 = q0
        self.place_root(wrist_pos, wrist_quat)
        self.t = 0.0
        self._pending: list[tuple[float, np.ndarray]] = []
        self._joint_clock = _Clock(1.0 / self.profile.joint_state_hz)
        self._joint_buf: list[JointState] = []
        for sensor in list(self.cameras.values()) + list(self.tactile.values()):
            sensor.reset()
        self._tactile_t = None
        self.fail_after = None
        self._support = False
        self._apply_loads()

    def reseed(self, *seed: int) -> None:
        """Restart the sensor-noise stream (joints, torques, cameras, tactile) from ``seed``.

        Args:
          *seed: integers (``default_rng`` entropy); the reality profile's seed is prepended,
            so a trial seeded by its own id reads the same noise wherever and after whatever it runs.
        """
        self.rng = np.random.default_rng([int(self.reality.seed), *map(int, seed)])

    def place_root(self, pos, quat) -> None:
        """Put the hand root (and its mocap target) at a pose instantly, before an episode starts."""
        pos = clamp_wrist(pos, self.limits)
        quat = np.asarray(quat, float) / np.linalg.norm(quat)
        q_hand = self.data.qpos[self.scene.hand_qpos_adr].copy() if self.data.time > 0 else self._q0
        self.data.qpos[:] = self.scene.initial_qpos(q_hand, self.object_rest, root_pos=pos, root_quat=quat)[0]
        self.data.qvel[:] = 0.0
        self.data.mocap_pos[self.scene.mocap_id] = pos
        self.data.mocap_quat[self.scene.mocap_id] = quat
        mujoco.mj_forward(self.model, self.data)

    def place_object(self, pos, quat) -> None:
        """Put the object at a pose (world frame, at rest) before an episode starts, as an operator
        sets it down; the hand stays where it is.

        Args:
          pos: (3,) position of the object body.
          quat: (4,) wxyz orientation.
        """
        a = self.scene.object_qpos_adr
        self.data.qpos[a:a + 3] = np.asarray(pos, float)
        self.data.qpos[a + 3:a + 7] = np.asarray(quat, float) / np.linalg.norm(quat)
        self.data.qvel[self.scene.object_dof_adr:self.scene.object_dof_adr + 6] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def set_gravity(self, direction) -> None:
        """Gravity along ``direction`` (world frame): the station turned so that the object's weight pulls that way."""
        d = np.asarray(direction, float)
        self.model.opt.gravity[:] = np.linalg.norm(GRAVITY) * d / np.linalg.norm(d)
        self._apply_loads()

    def support_object(self, on: bool) -> None:
        """A fixture carries the object's weight (``on``) or lets go; reset() lets go too."""
        self._support = bool(on)
        self._apply_loads()

    def _apply_loads(self) -> None:
        # the arm and the servos' gravity feed-forward carry the hand's weight; without it the fingers
        # sag on their soft position servos and validated grasps closed off target under gravity
        m, d = self.model, self.data
        g = m.opt.gravity
        d.xfrc_applied[self._hand_bodies, :3] = -self.reality.hand_weight_carried * m.body_mass[self._hand_bodies, None] * g
        body = self.scene.object_body
        d.xfrc_applied[body, :3] = -m.body_mass[body] * g if self._support else 0.0

    def object_quat(self) -> np.ndarray:
        return self.data.xquat[self.scene.object_body].copy()

    def set_root_pose(self, pos, quat) -> np.ndarray:
        """Place the hand root (the arm's flange), clamped into the workspace box; returns the used position."""
        pos = clamp_wrist(pos, self.limits)
        self.data.mocap_pos[self.scene.mocap_id] = pos
        self.data.mocap_quat[self.scene.mocap_id] = np.asarray(quat, float) / np.linalg.norm(quat)
        return pos

    def command(self, q: np.ndarray) -> None:
        """Queue joint targets; they reach the servos after the profile's latency."""
        self._pending.append((self.t + self.reality.command_latency_s, np.asarray(q, float).copy()))

    def advance_to(self, t_end: float) -> None:
        """Step physics until ``t_end``, sampling every sensor at its own rate."""
        m, d = self.model, self.data
        while self.t + 1e-9 < t_end:
            while self._pending and self._pending[0][0] <= self.t + 1e-9:
                d.ctrl[self.scene.actuator_ids] = self._pending.pop(0)[1]
            mujoco.mj_step(m, d)
            self.t = float(d.time)
            if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0 or not np.all(np.isfinite(d.qpos)):
                raise SimulationError(f"sim stand-in diverged at t={self.t:.3f}s (NaN state); lower the timestep")
            if self._joint_clock.due(self.t):
                self._sample_joints()
            for cam in self.cameras.values():
                if cam.clock.due(self.t):
                    cam.capture()
            for tac in self.tactile.values():
                if tac.clock.due(self.t):
                    tac.capture()

    # ------------------------------------------------------------- sensing
    def _sample_joints(self):
        d, r = self.data, self.reality
        q = d.qpos[self.scene.hand_qpos_adr] + self.rng.normal(0, r.joint_noise_std, self.hand.dof) if r.joint_noise_std else d.qpos[self.scene.hand_qpos_adr].copy()
        tau = d.actuator_force[self.scene.actuator_ids] + self.rng.normal(0, r.torque_noise_std, self.hand.dof) if r.torque_noise_std else d.actuator_force[self.scene.actuator_ids].copy()
        self._joint_buf.append(JointState(self.t, q, d.qvel[self.scene.hand_dof_adr].copy(), tau))

    def finger_contacts(self) -> dict[str, bool]:
        """Which fingers (and the palm) touch the object now (physics ground truth)."""
        d, m = self.data, self.model
        touching = dict.fromkeys(list(self.fingers) + ["palm"], False)
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom[0]), int(c.geom[1])
            if g1 in self._object_geoms:
                g1, g2 = g2, g1
            if g2 not in self._object_geoms:
                continue
            finger = self._finger_of_body.get(int(m.geom_bodyid[g1]))
            if finger is not None:
                touching[finger] = True
        return touching

    def object_pos(self) -> np.ndarray:
        return self.data.xpos[self.scene.object_body].copy()

    def palm_pos(self) -> np.ndarray:
        root = self.model.body(self.hand.config.root_body).id
        return self.data.xpos[root].copy()

    def renderer(self) -> OffscreenRenderer:
        if self._renderer is None:
            w = max(c.width for c in self.cameras.values())
            h = max(c.height for c in self.cameras.values())
            self._renderer = OffscreenRenderer(self.model, w, h)
        return self._renderer

    def tactile_frame(self):
        return render_tactile(self.model, self.data, self.hand, self.obj, self.scale, self.tactile_config)

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class SimHand:
    """:class:`HandDriver` of the twin (joint states at the profile's 100 Hz)."""

    def __init__(self, rig: SimRig):
        self.rig = rig
        self.joint_names = rig.hand.joint_names
        self.lower, self.upper = rig.hand.lower, rig.hand.upper
        self._stopped = False

    def _check_alive(self):
        if self.rig.fail_after is not None and self.rig.t >= self.rig.fail_after:
            raise DriverTimeout(f"sim hand: no joint state since t={self.rig.fail_after:.2f}s (injected fault)")

    def read_joint_states(self) -> list[JointState]:
        self._check_alive()
        out, self.rig._joint_buf = self.rig._joint_buf, []
        return out

    def send_targets(self, q: np.ndarray) -> None:
        self._check_alive()
        if not self._stopped:
            self.rig.command(q)

    def estop(self) -> None:
        self._stopped = True
        self.rig.command(self.rig.data.qpos[self.rig.scene.hand_qpos_adr].copy())

    def close(self) -> None:
        pass


class SimCamera:
    """:class:`Camera` of the twin: ``overview`` looks at the table at 45°, ``wrist`` follows the hand."""

    def __init__(self, rig: SimRig, name: str, width: int, height: int, fps: float):
        self.rig, self.name, self.width, self.height, self.fps = rig, name, width, height, fps
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.reset()

    def reset(self):
        self.clock = _Clock(1.0 / self.fps)
        self._buf: list[ImageFrame] = []

    def capture(self):
        cam = self.camera
        if self.name == "wrist":
            cam.lookat[:] = self.rig.palm_pos() + np.array([0.0, 0.0, -0.05])
            cam.distance, cam.azimuth, cam.elevation = 0.25, 0.0, -60.0
        else:
            cam.lookat[:] = (0.0, 0.0, 0.08)
            cam.distance, cam.azimuth, cam.elevation = 0.7, 135.0, -45.0
        rgb = self.rig.renderer().render(self.rig.model, self.rig.data, cam)[: self.height, : self.width]
        if self.rig.reality.camera_noise_std:
            rgb = np.clip(rgb + self.rig.rng.normal(0, self.rig.reality.camera_noise_std, rgb.shape), 0, 255).astype(np.uint8)
        self._buf.append(ImageFrame(self.rig.t, rgb))

    def read(self) -> list[ImageFrame]:
        out, self._buf = self._buf, []
        return out

    def close(self):
        pass


class SimTactile:
    """:class:`TactileSensor` of the twin: depth image of the pad, blurred/noisy/dropping per the reality profile."""

    def __init__(self, rig: SimRig, finger: str, fps: float):
        self.rig, self.finger, self.fps = rig, finger, fps
        self.reset()

    def reset(self):
        self.clock = _Clock(1.0 / self.fps)
        self._buf: list[TactileReading] = []
        self.drop_between: tuple[float, float] | None = None     # injected fault: stream lost in [t0, t1)
        self._cache_t = None

    def capture(self):
        from dexfactory.tactile import to_uint8  # noqa: PLC0415

        rig, r = self.rig, self.rig.reality
        if self.drop_between and self.drop_between[0] <= rig.t < self.drop_between[1]:
            return
        if r.tactile_dropout_prob and rig.rng.random() < r.tactile_dropout_prob:
            return
        # all pads are rendered in one call; share it between the fingers sampled at this instant
        if rig._tactile_t != rig.t:
            rig._tactile_frame, rig._tactile_t = rig.tactile_frame(), rig.t
        depth = np.asarray(rig._tactile_frame.depth[rig._sensor_index[self.finger]])
        img = to_uint8(depth, rig.tactile_config).astype(np.float64)
        if r.tactile_blur_sigma_px:
            img = gaussian_filter(img, r.tactile_blur_sigma_px)
        if r.tactile_noise_std:
            img = img + rig.rng.normal(0, r.tactile_noise_std, img.shape)
        self._buf.append(TactileReading(rig.t, np.clip(np.rint(img), 0, 255).astype(np.uint8), depth))

    def read(self) -> list[TactileReading]:
        out, self._buf = self._buf, []
        return out

    def close(self):
        pass
