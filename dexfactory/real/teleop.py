"""Teleoperation sources: the human hand pose that the retargeter maps to robot targets.

Every source yields :class:`HumanHandFrame`s (25 keypoints in the wrist frame + the wrist
pose in the station frame) through ``poll(t)``:

- :class:`VRStream` / :class:`UdpVRReceiver` — live hand tracking (Meta Quest: 25 joints, 60 Hz)
- :class:`RecordedSource` — a recorded file (``.npz``) of either kind, replayed on the clock
- :class:`GloveSource` — a data glove (18–22 joint angles at 100 Hz), turned into keypoints by
  the :class:`HumanHandModel`, so one retargeter serves both
- :class:`ScriptedOperator` — synthetic operator for a target grasp type, with noise, skill, fatigue

Wrist frame (right hand): origin at the wrist, +x along the middle finger, +z out of the palm,
+y towards the little finger (so the thumb is on -y, as in the robot hands' root frames).
"""

from __future__ import annotations

import queue
import socket
import struct
import threading
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from dexfactory.scene.frames import rotate_about
from dexfactory.errors import ConfigError, DataError

FINGERS = ("thumb", "index", "middle", "ring", "little")
# 25 keypoints: wrist, thumb (metacarpal, proximal, distal, tip), 4 × (metacarpal, proximal, intermediate, distal, tip)
KEYPOINT_NAMES = ("wrist",) + tuple(f"thumb_{j}" for j in ("metacarpal", "proximal", "distal", "tip")) + tuple(
    f"{f}_{j}" for f in FINGERS[1:] for j in ("metacarpal", "proximal", "intermediate", "distal", "tip"))
N_KEYPOINTS = len(KEYPOINT_NAMES)
assert N_KEYPOINTS == 25
TIP_INDEX = {f: KEYPOINT_NAMES.index(f"{f}_tip") for f in FINGERS}
VR_RATE_HZ = 60.0
GLOVE_RATE_HZ = 100.0


@dataclass(frozen=True)
class HumanHandFrame:
    t: float
    keypoints: np.ndarray                 # (25, 3) m, wrist frame
    wrist_pos: np.ndarray                 # (3,) m, station frame
    wrist_quat: np.ndarray                # (4,) wxyz, station frame

    def as_vector(self) -> np.ndarray:
        """Flat (25*3 + 7,) float32 record: keypoints, wrist position, wrist quaternion."""
        return np.concatenate([self.keypoints.ravel(), self.wrist_pos, self.wrist_quat]).astype(np.float32)

    @classmethod
    def from_vector(cls, t: float, v: np.ndarray) -> "HumanHandFrame":
        v = np.asarray(v, float)
        return cls(float(t), v[:75].reshape(25, 3), v[75:78], v[78:82])


# ---------------------------------------------------------------- human hand model
@dataclass(frozen=True)
class HumanPose:
    """Joint angles of the human hand model (rad)."""

    flex: np.ndarray                      # (5, 3): MCP, PIP, DIP per finger (thumb: CMC, MCP, IP)
    abduct: np.ndarray                    # (5,) spread at the MCP (thumb: spread from the index)
    opposition: float = 0.0               # thumb rotation out of the palm plane, 0 … π/2


@dataclass(frozen=True)
class HumanHandModel:
    """A kinematic adult hand (bone lengths scaled by ``size``, 1.0 ≈ 19 cm hand length)."""

    size: float = 1.0
    # (metacarpal base, MCP) positions in the wrist frame and phalanx lengths per finger, metres
    mcp: tuple = ((0.030, 0.022, -0.012), (0.090, 0.022, 0.0), (0.092, 0.002, 0.0),
                  (0.087, -0.016, 0.0), (0.078, -0.032, 0.0))
    metacarpal_base: tuple = ((0.012, 0.012, -0.010), (0.015, 0.012, 0.0), (0.015, 0.002, 0.0),
                              (0.015, -0.010, 0.0), (0.015, -0.020, 0.0))
    phalanges: tuple = ((0.038, 0.032, 0.028), (0.044, 0.026, 0.022), (0.048, 0.030, 0.023),
                        (0.045, 0.029, 0.023), (0.036, 0.021, 0.020))

    def keypoints(self, pose: HumanPose) -> np.ndarray:
        """(25, 3) keypoints in the wrist frame for ``pose``."""
        z = np.array([0.0, 0.0, 1.0])
        pts = [np.zeros(3)]
        for i, finger in enumerate(FINGERS):
            base = np.asarray(self.mcp[i]) * self.size
            lengths = np.asarray(self.phalanges[i]) * self.size
            if finger == "thumb":
                spread = 0.9 + pose.abduct[0]
                d = np.array([np.cos(spread), np.sin(spread) * np.cos(pose.opposition), np.sin(spread) * np.sin(pose.opposition)])
                bend_towards = _unit(np.array([0.35, -0.75, 0.55]))      # across the palm, out of it
                axis = _unit(np.cross(d, bend_towards))
                chain = [np.asarray(self.metacarpal_base[0]) * self.size, base]
            else:
                d = np.array([np.cos(pose.abduct[i]), np.sin(pose.abduct[i]), 0.0])
                axis = _unit(np.cross(d, z))
                chain = [np.asarray(self.metacarpal_base[i]) * self.size, base]
            p, angle = base, 0.0
            for k in range(3):
                angle += pose.flex[i, k]
                p = p + lengths[k] * rotate_about(d, axis, angle)
                chain.append(p)
            pts.extend(chain if finger != "thumb" else chain[1:])
        # built as a mirror image (thumb on +y) for readable tables; flip to the right hand
        return np.asarray(pts) * np.array([1.0, -1.0, 1.0])

    def palm_center(self) -> np.ndarray:
        return np.mean([self.mcp[i] for i in range(1, 5)], axis=0) * self.size * np.array([0.6, -1.0, 1.0])


def _unit(v):
    return v / np.linalg.norm(v)


def _posture(flex, abduct, opposition):
    return HumanPose(np.asarray(flex, float), np.asarray(abduct, float), float(opposition))


OPEN_POSE = _posture([[0.1, 0.1, 0.05]] + [[0.05, 0.05, 0.02]] * 4, [0.0, 0.12, 0.0, -0.10, -0.2], 0.2)
# Closed postures per grasp family (Feix names); the scripted operator closes from OPEN_POSE towards these.
GRASP_POSTURES: dict[str, HumanPose] = {
    "medium_wrap": _posture([[0.5, 0.4, 0.3], [0.9, 1.0, 0.6], [0.9, 1.0, 0.6], [0.9, 1.0, 0.6], [0.9, 1.0, 0.6]],
                            [0.1, 0.05, 0.0, -0.05, -0.1], 1.0),
    "power_sphere": _posture([[0.5, 0.4, 0.3], [0.7, 0.8, 0.5], [0.7, 0.8, 0.5], [0.7, 0.8, 0.5], [0.7, 0.8, 0.5]],
                             [0.2, 0.2, 0.0, -0.2, -0.35], 1.1),
    # pinch postures fitted so the thumb tip meets the index (and middle) tip ~1.2 cm apart
    "tip_pinch": _posture([[0.30, 0.28, 0.17], [0.87, 0.99, 0.66], [0.3, 0.3, 0.2], [0.3, 0.3, 0.2], [0.3, 0.3, 0.2]],
                          [0.01, 0.0, 0.0, -0.1, -0.2], 1.0),
    "tripod": _posture([[0.18, 0.21, 0.25], [1.03, 1.12, 0.65], [0.96, 1.33, 0.63], [0.3, 0.3, 0.2], [0.3, 0.3, 0.2]],
                       [0.0, 0.05, -0.05, -0.1, -0.2], 1.26),
    "lateral": _posture([[0.3, 0.3, 0.3], [1.0, 1.1, 0.6], [1.0, 1.1, 0.6], [1.0, 1.1, 0.6], [1.0, 1.1, 0.6]],
                              [-0.2, 0.0, 0.0, -0.05, -0.1], 0.3),
    "palmar_pinch": _posture([[0.30, 0.30, 0.10], [0.80, 0.90, 0.40], [0.3, 0.3, 0.2], [0.3, 0.3, 0.2], [0.3, 0.3, 0.2]],
                             [0.01, 0.0, 0.0, -0.1, -0.2], 1.0),
}
_FAMILY = {"power": "medium_wrap", "intermediate": "lateral", "precision": "tripod"}


@dataclass(frozen=True)
class CalibrationPosture:
    """A posture the operator shows at calibration; ``pinch``: fingers whose tips touch the thumb's."""

    pose: HumanPose
    pinch: tuple[str, ...] = ()


# What the operator shows once per session besides the open hand (AnyTeleop-style calibration): a fist
# and thumb-to-finger pinches; the retargeter maps each onto the robot's own pose for it.
CALIBRATION_POSTURES: dict[str, CalibrationPosture] = {
    # the tightest curl any grasp posture asks for (the lateral pinch's fingers), thumb wrapped over them
    "fist": CalibrationPosture(_posture([[0.5, 0.4, 0.3]] + [[1.0, 1.1, 0.6]] * 4, [0.1, 0.05, 0.0, -0.05, -0.1], 1.0)),
    "pinch_index": CalibrationPosture(GRASP_POSTURES["tip_pinch"], ("index",)),
    "pinch_index_middle": CalibrationPosture(GRASP_POSTURES["tripod"], ("index", "middle")),
}


def grasp_posture(grasp) -> HumanPose:
    """Closed posture for a Feix id/name: its own entry, else the one of its power/intermediate/precision family."""
    from dexfactory.taxonomy import grasp_type  # noqa: PLC0415 - owned by the lead; imported when used

    g = grasp_type(grasp)
    key = g.name.lower().replace(" ", "_")
    return GRASP_POSTURES.get(key, GRASP_POSTURES[_FAMILY[g.category]])


def blend(a: HumanPose, b: HumanPose, s: float) -> HumanPose:
    return HumanPose(a.flex + s * (b.flex - a.flex), a.abduct + s * (b.abduct - a.abduct),
                     a.opposition + s * (b.opposition - a.opposition))


# ---------------------------------------------------------------- sources
class PollingSource:
    """Base: a time-ordered list of frames released as the clock passes their timestamps."""

    rate_hz: float = VR_RATE_HZ

    def __init__(self, frames: list[HumanHandFrame] | None = None):
        self._frames = list(frames or [])
        self._next = 0

    def poll(self, t: float) -> list[HumanHandFrame]:
        out = []
        while self._next < len(self._frames) and self._frames[self._next].t <= t + 1e-9:
            out.append(self._frames[self._next])
            self._next += 1
        return out

    @property
    def duration(self) -> float:
        return self._frames[-1].t if self._frames else 0.0

    @property
    def exhausted(self) -> bool:
        return self._next >= len(self._frames)


class VRStream:
    """Live hand-tracking stream: the tracker callback calls :meth:`push`, the recorder :meth:`poll`s."""

    rate_hz = VR_RATE_HZ

    def __init__(self, maxsize: int = 1024):
        self._q: queue.Queue[HumanHandFrame] = queue.Queue(maxsize)
        self._held: list[HumanHandFrame] = []

    def push(self, frame: HumanHandFrame) -> None:
        if frame.keypoints.shape != (N_KEYPOINTS, 3):
            raise DataError(f"VR frame: keypoints shape {frame.keypoints.shape}, expected (25, 3)")
        self._q.put_nowait(frame)

    def poll(self, t: float) -> list[HumanHandFrame]:
        while True:
            try:
                self._held.append(self._q.get_nowait())
            except queue.Empty:
                break
        out = [f for f in self._held if f.t <= t + 1e-9]
        self._held = [f for f in self._held if f.t > t + 1e-9]
        return out


class UdpVRReceiver(VRStream):
    """Receives tracker packets on UDP: float64 timestamp + 82 float32 (see :meth:`HumanHandFrame.as_vector`).

    A small bridge app on the headset (or its PC link) sends one packet per tracked frame.
    """

    PACKET = struct.Struct("<d82f")

    def __init__(self, host: str = "127.0.0.1", port: int = 0):
        super().__init__()
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind((host, port))
        self.sock.settimeout(0.05)
        self.address = self.sock.getsockname()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    @classmethod
    def encode(cls, frame: HumanHandFrame) -> bytes:
        return cls.PACKET.pack(frame.t, *frame.as_vector())

    def _run(self):
        while not self._stop.is_set():
            try:
                data, _ = self.sock.recvfrom(self.PACKET.size + 16)
            except (TimeoutError, socket.timeout):
                continue
            except OSError:
                break
            if len(data) != self.PACKET.size:
                continue          # not one of ours; a real bridge logs it
            t, *v = self.PACKET.unpack(data)
            self.push(HumanHandFrame.from_vector(t, np.asarray(v)))

    def close(self):
        self._stop.set()
        self._thread.join(timeout=1.0)
        self.sock.close()


def save_recording(path: str | Path, frames: list[HumanHandFrame], kind: str = "vr") -> Path:
    """Write frames to ``.npz`` (t, keypoints, wrist_pos, wrist_quat, kind)."""
    path = Path(path)
    np.savez(path, t=np.array([f.t for f in frames]), keypoints=np.stack([f.keypoints for f in frames]),
             wrist_pos=np.stack([f.wrist_pos for f in frames]), wrist_quat=np.stack([f.wrist_quat for f in frames]),
             kind=np.array(kind))
    return path


class RecordedSource(PollingSource):
    """Replays a recording made by :func:`save_recording` (or a converted headset log)."""

    def __init__(self, path: str | Path, t0: float = 0.0):
        path = Path(path)
        try:
            z = np.load(path)
            t, kp, wp, wq = z["t"], z["keypoints"], z["wrist_pos"], z["wrist_quat"]
        except (OSError, KeyError, ValueError) as exc:
            raise DataError(f"{path}: not a hand-pose recording (needs t, keypoints, wrist_pos, wrist_quat): {exc}") from exc
        if kp.ndim != 3 or kp.shape[1:] != (N_KEYPOINTS, 3):
            raise DataError(f"{path}: keypoints shape {kp.shape}, expected (N, 25, 3)")
        t = t - t[0] + t0
        super().__init__([HumanHandFrame(float(t[i]), kp[i], wp[i], wq[i]) for i in range(len(t))])
        self.rate_hz = float(1.0 / np.median(np.diff(t))) if len(t) > 1 else VR_RATE_HZ


# CyberGlove-III-style 22-sensor layout; an 18-sensor glove drops the four finger DIP sensors.
GLOVE_22 = ("thumb_rot", "thumb_mcp", "thumb_ip", "thumb_abd",
            "index_mcp", "index_pip", "index_dip", "middle_mcp", "middle_pip", "middle_dip",
            "ring_mcp", "ring_pip", "ring_dip", "little_mcp", "little_pip", "little_dip",
            "index_middle_abd", "middle_ring_abd", "ring_little_abd", "palm_arch", "wrist_pitch", "wrist_yaw")
GLOVE_18 = tuple(n for n in GLOVE_22 if not n.endswith("_dip"))


@dataclass(frozen=True)
class GloveFrame:
    t: float
    angles: np.ndarray                    # (n_sensors,) rad, in the glove layout's order


def glove_pose(angles: np.ndarray, layout: tuple[str, ...]) -> HumanPose:
    """Map glove sensor angles to the hand model (missing DIPs follow 2/3 of the PIP, as in human hands)."""
    a = dict(zip(layout, np.asarray(angles, float)))
    flex = np.zeros((5, 3))
    flex[0] = [a.get("thumb_rot", 0.0) * 0.5, a.get("thumb_mcp", 0.0), a.get("thumb_ip", 0.0)]
    for i, f in enumerate(FINGERS[1:], start=1):
        pip = a.get(f"{f}_pip", 0.0)
        flex[i] = [a.get(f"{f}_mcp", 0.0), pip, a.get(f"{f}_dip", 2.0 / 3.0 * pip)]
    im, mr, rl = a.get("index_middle_abd", 0.0), a.get("middle_ring_abd", 0.0), a.get("ring_little_abd", 0.0)
    abduct = np.array([a.get("thumb_abd", 0.0), im, 0.0, -mr, -mr - rl])
    return HumanPose(flex, abduct, float(np.clip(a.get("thumb_rot", 0.0), 0.0, np.pi / 2)))


class GloveSource(PollingSource):
    """A data glove (18–22 angles at 100 Hz) turned into 25-keypoint frames for the retargeter.

    ``frames`` come from the glove SDK callback (live) or a recording; the wrist pose comes from
    a separate tracker (default: fixed at ``wrist_pos`` with the palm down).
    """

    rate_hz = GLOVE_RATE_HZ

    def __init__(self, glove_frames: list[GloveFrame], layout: tuple[str, ...] = GLOVE_22,
                 model: HumanHandModel = HumanHandModel(), wrist_pos=(0.0, 0.0, 0.2),
                 wrist_quat=(0.0, 1.0, 0.0, 0.0)):
        if not 18 <= len(layout) <= 22:
            raise ConfigError(f"glove layout has {len(layout)} sensors; gloves give 18-22 joint angles")
        for g in glove_frames:
            if g.angles.shape != (len(layout),):
                raise DataError(f"glove frame at t={g.t}: {g.angles.shape[0]} angles for a {len(layout)}-sensor layout")
        self.layout, self.model = layout, model
        super().__init__([HumanHandFrame(g.t, model.keypoints(glove_pose(g.angles, layout)),
                                         np.asarray(wrist_pos, float), np.asarray(wrist_quat, float))
                          for g in glove_frames])


# ---------------------------------------------------------------- scripted operator
PHASES = ("approach", "pregrasp", "grasp", "hold", "lift")


@dataclass(frozen=True)
class EpisodeScript:
    """Durations (s) of the scripted episode's phases; the stable grasp = hold + lift."""

    approach: float = 1.0
    pregrasp: float = 0.5
    grasp: float = 1.0
    hold: float = 1.0
    lift: float = 2.0
    lift_height: float = 0.10
    approach_distance: float = 0.08

    @property
    def duration(self) -> float:
        return self.approach + self.pregrasp + self.grasp + self.hold + self.lift

    def phase_at(self, t: float) -> str:
        edges = np.cumsum([self.approach, self.pregrasp, self.grasp, self.hold, self.lift])
        return PHASES[min(int(np.searchsorted(edges, t, side="right")), len(PHASES) - 1)]


@dataclass
class ScriptedOperator:
    """A synthetic operator performing a target grasp type, for tests, rehearsals and sim sessions.

    ``noise_mm``: tracking jitter on every keypoint. ``skill`` ∈ [0, 1]: lower skill gives posture
    errors (wrong closure), hand placement errors and occasional tracking glitches (jumps).
    ``fatigue_per_episode``: tremor and placement error grow with every episode since the last rest.
    """

    operator_id: str = "scripted"
    skill: float = 0.9
    noise_mm: float = 1.0
    fatigue_per_episode: float = 0.01
    hand_size: float = 1.0
    squeeze: float = 1.0               # closes this much past the grasp posture (flexion scale), to press
    seed: int = 0
    script: EpisodeScript = field(default_factory=EpisodeScript)
    episodes_done: int = 0

    def __post_init__(self):
        if not 0.0 <= self.skill <= 1.0:
            raise ConfigError(f"scripted operator {self.operator_id}: skill {self.skill} must be in [0, 1]")
        self.model = HumanHandModel(size=self.hand_size)
        self._rng = np.random.default_rng(self.seed)

    @property
    def fatigue(self) -> float:
        return self.fatigue_per_episode * self.episodes_done

    def rest(self) -> None:
        self.episodes_done = 0

    def open_keypoints(self) -> np.ndarray:
        """Keypoints of the flat open hand (for retargeting calibration)."""
        return self.model.keypoints(OPEN_POSE)

    def calibration_keypoints(self) -> dict[str, tuple[np.ndarray, tuple[str, ...]]]:
        """(keypoints, pinching fingers) of each calibration posture, closed as this operator closes
        a grasp (``squeeze`` included): the mapping is fitted to the closures it will be asked for."""
        return {k: (self.model.keypoints(HumanPose(c.pose.flex * self.squeeze, c.pose.abduct, c.pose.opposition)),
                    c.pinch) for k, c in CALIBRATION_POSTURES.items()}

    def episode(self, grasp, grasp_wrist_pos: np.ndarray, rate_hz: float = VR_RATE_HZ,
                wrist_quat=(0.0, 1.0, 0.0, 0.0)) -> tuple[list[HumanHandFrame], list[str]]:
        """Frames at ``rate_hz`` and their phase names for one demonstration of ``grasp``.

        ``grasp_wrist_pos``: where the operator puts the wrist to grasp (station frame); the
        default orientation (w,x,y,z = 0,1,0,0) turns the palm down.
        """
        rng, s = self._rng, self.script
        closed = grasp_posture(grasp)
        closed = HumanPose(closed.flex * self.squeeze, closed.abduct, closed.opposition)
        fatigue = self.fatigue
        err = (1.0 - self.skill)
        closed = HumanPose(closed.flex * (1.0 + rng.normal(0, 0.15 * err, closed.flex.shape)),
                           closed.abduct + rng.normal(0, 0.1 * err, 5), closed.opposition * (1 + rng.normal(0, 0.1 * err)))
        place_err = rng.normal(0, 0.004 * err + 0.002 * fatigue, 3)
        target = np.asarray(grasp_wrist_pos, float) + place_err
        palm_normal = np.zeros(9)
        mujoco.mju_quat2Mat(palm_normal, np.asarray(wrist_quat, float))
        start = target - s.approach_distance * palm_normal.reshape(3, 3)[:, 2]    # come in along the palm normal
        n = int(round(s.duration * rate_hz))
        tremor_mm = self.noise_mm * (1.0 + 2.0 * fatigue)
        glitch_p = 0.002 * err
        frames, phases = [], []
        base_open = self.model.keypoints(OPEN_POSE)
        for k in range(n):
            t = k / rate_hz
            phase = s.phase_at(t)
            if phase == "approach":
                a = _smooth(t / s.approach)
                wrist, pose_s = start + a * (target - start), 0.0
            elif phase == "pregrasp":
                wrist, pose_s = target, 0.25 * _smooth((t - s.approach) / s.pregrasp)
            elif phase == "grasp":
                wrist, pose_s = target, 0.25 + 0.75 * _smooth((t - s.approach - s.pregrasp) / s.grasp)
            elif phase == "hold":
                wrist, pose_s = target, 1.0
            else:
                a = _smooth((t - s.approach - s.pregrasp - s.grasp - s.hold) / (0.6 * s.lift))
                wrist, pose_s = target + np.array([0.0, 0.0, s.lift_height * a]), 1.0
            kp = base_open if pose_s == 0.0 else self.model.keypoints(blend(OPEN_POSE, closed, pose_s))
            kp = kp + rng.normal(0, tremor_mm * 1e-3, kp.shape)
            if rng.random() < glitch_p:
                kp = kp + rng.normal(0, 0.03, (1, 3))           # tracking glitch: the whole hand jumps
            frames.append(HumanHandFrame(t, kp, wrist + rng.normal(0, tremor_mm * 1e-3, 3),
                                         np.asarray(wrist_quat, float)))
            phases.append(phase)
        self.episodes_done += 1
        return frames, phases


def _smooth(x: float) -> float:
    x = float(np.clip(x, 0.0, 1.0))
    return x * x * (3 - 2 * x)
