"""Recorder: the 20 Hz teleoperation loop and crash-safe multi-rate episode capture.

Every control step: read joint states (100 Hz stream), take the newest human pose (60 Hz),
retarget, pass the targets through the safety layer to the driver, and keep the raw human
pose, the commanded targets and the residual. Cameras (30 Hz) and tactile sensors (30 Hz)
stream at their own rates. Raw streams are appended to the episode file as they arrive
(``/raw/...``); when the episode ends they are aligned to the 20 Hz timeline — joint states
and human pose by linear interpolation, images and tactile frames by the latest frame at or
before each tick — and the episode is written per DESIGN.md and renamed into place. A device
that stops answering aborts the episode: the file stays ``<name>.h5.partial`` with
``complete = False``, never in the dataset.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import mujoco
import numpy as np

from dexfactory.data.align import latest_at as _latest_at
from dexfactory.data.episodes import EpisodeData, EpisodeWriter, NormBounds, write_sidecar
from dexfactory.errors import SimulationError
from dexfactory.real.interfaces import HardwareError
from dexfactory.real.retarget import Retargeter
from dexfactory.real.safety import SafeHand, SafetyLimits
from dexfactory.real.teleop import PHASES, HumanHandFrame, HumanHandModel


class Station(Protocol):
    """What the recorder drives: a hand, sensors, the arm's wrist pose, and a clock."""

    driver: object
    cameras: dict
    tactile: dict
    t: float

    def advance_to(self, t: float) -> None: ...
    def set_root_pose(self, pos, quat) -> np.ndarray: ...


class WallClockStation:
    """Real hardware: devices + a wall clock (``advance_to`` sleeps); the arm is driven by ``set_root_pose``."""

    def __init__(self, driver, cameras: dict, tactile: dict, arm=None):
        self.driver, self.cameras, self.tactile, self.arm = driver, cameras, tactile, arm
        self._t0 = time.monotonic()

    @property
    def t(self) -> float:
        return time.monotonic() - self._t0

    def advance_to(self, t: float) -> None:
        delay = t - self.t
        if delay > 0:
            time.sleep(delay)

    def set_root_pose(self, pos, quat):
        if self.arm is not None:
            self.arm.move_to(pos, quat)
        return np.asarray(pos)


def robot_root_pose(frame: HumanHandFrame, retargeter: Retargeter, human_palm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Robot root pose that puts the robot's palm centre where the operator's palm centre is."""
    cal = retargeter.calibration
    r_wrist = np.zeros(9)
    mujoco.mju_quat2Mat(r_wrist, np.asarray(frame.wrist_quat, float))
    r_wrist = r_wrist.reshape(3, 3)
    r_root = r_wrist @ cal.rotation.T
    palm_r = np.asarray(retargeter.hand.config.palm_frame.pos)
    pos = frame.wrist_pos + r_wrist @ human_palm - r_root @ palm_r
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, r_root.ravel())
    return pos, quat


@dataclass
class StepLog:
    t: list = field(default_factory=list)
    action: list = field(default_factory=list)
    residual: list = field(default_factory=list)
    human: list = field(default_factory=list)
    phase: list = field(default_factory=list)
    root_pos: list = field(default_factory=list)
    contacts: list = field(default_factory=list)
    palm: list = field(default_factory=list)
    object_pos: list = field(default_factory=list)


@dataclass
class EpisodeResult:
    path: Path | None
    status: str                       # "complete" | "aborted"
    reason: str = ""
    n_steps: int = 0
    wall_s: float = 0.0


class Recorder:
    """Runs teleoperated episodes on a :class:`Station` and writes them to ``out_dir``."""

    def __init__(self, station: Station, retargeter: Retargeter, limits: SafetyLimits, out_dir: str | Path,
                 *, control_hz: float = 20.0, camera_fps: float = 30.0, tactile_fps: float = 30.0,
                 human_model: HumanHandModel | None = None):
        self.station, self.retargeter = station, retargeter
        self.control_hz = control_hz
        self.camera_fps, self.tactile_fps = camera_fps, tactile_fps
        self.out_dir = Path(out_dir)
        self.hand = retargeter.hand
        self.safe = SafeHand(station.driver, limits, 1.0 / control_hz)
        self.bounds = NormBounds.from_hand(self.hand)
        self.human_palm = (human_model or HumanHandModel()).palm_center()
        self.fingers = tuple(self.hand.fingers)

    def record(self, episode_id: str, source, metadata: dict, *, duration: float, phases=None,
               practice: bool = False, label=None) -> EpisodeResult:
        """One episode of ``duration`` s from a teleop ``source`` (``poll(t)``).

        ``phases``: optional callable t -> phase name (the scripted operator's script), stored per step.
        Practice episodes go to ``out_dir/practice/`` and are flagged, so they never enter the dataset.
        ``label``: optional callable EpisodeData -> dict of metadata (e.g. task success) set before writing.
        """
        wall0 = time.perf_counter()
        directory = self.out_dir / "practice" if practice else self.out_dir
        path = directory / f"{episode_id}.h5"
        meta = {"source": "real", "practice": practice, "hand": self.hand.name, "control_hz": self.control_hz,
                **metadata}
        st = self.station
        n_steps = int(round(duration * self.control_hz))
        log = StepLog()
        raw_joint_t, raw_q, raw_tau = [], [], []
        raw_human_t, raw_human = [], []
        cam_t = {c: [] for c in st.cameras}
        cam_img = {c: [] for c in st.cameras}
        tac_t = {f: [] for f in st.tactile}
        tac_img = {f: [] for f in st.tactile}
        latest: HumanHandFrame | None = None
        self.retargeter.reset()
        self.safe.start_episode()
        first = source.poll(0.0)
        if first and hasattr(st, "place_root"):     # bring the hand to the operator's start pose before t = 0
            st.place_root(*robot_root_pose(first[0], self.retargeter, self.human_palm))
        try:
            with EpisodeWriter(path, self.bounds, meta) as writer:
                for k in range(n_steps):
                    t = k / self.control_hz
                    st.advance_to(t)
                    states = self.safe.read_joint_states()
                    if states:
                        ts = np.array([s.t for s in states])
                        q = np.stack([s.position for s in states])
                        tau = np.stack([s.torque for s in states])
                        raw_joint_t.append(ts), raw_q.append(q), raw_tau.append(tau)
                        writer.append_raw("joint_states/position", ts, q)
                    frames = source.poll(t)
                    if k == 0:
                        frames = first + frames
                    if frames:
                        raw_human_t.extend(f.t for f in frames)
                        raw_human.extend(f.as_vector() for f in frames)
                        writer.append_raw("human_pose", np.array([f.t for f in frames]),
                                          np.stack([f.as_vector() for f in frames]))
                        latest = frames[-1]
                    if latest is None:
                        raise HardwareError(f"episode {episode_id}: no human pose from the teleop source by t={t:.2f}s")
                    q_target, residual, _ = self.retargeter.step(latest.keypoints)
                    root_pos, root_quat = robot_root_pose(latest, self.retargeter, self.human_palm)
                    root_pos = st.set_root_pose(root_pos, root_quat)
                    action = self.safe.send_targets(q_target)
                    log.t.append(t), log.action.append(action), log.residual.append(residual)
                    log.human.append(latest.as_vector()), log.root_pos.append(root_pos)
                    log.phase.append(phases(t) if phases else "")
                    if hasattr(st, "finger_contacts"):
                        c = st.finger_contacts()
                        log.contacts.append([c[f] for f in self.fingers])
                        log.palm.append(bool(c.get("palm", False)))
                        log.object_pos.append(st.object_pos())
                    for name, cam in st.cameras.items():
                        for fr in cam.read():
                            cam_t[name].append(fr.t), cam_img[name].append(fr.rgb)
                    for finger, sensor in st.tactile.items():
                        got = sensor.read()
                        for fr in got:
                            tac_t[finger].append(fr.t), tac_img[finger].append(fr.image)
                        if got:
                            writer.append_raw(f"tactile/{finger}", np.array([fr.t for fr in got]),
                                              np.stack([fr.image for fr in got]))
                    if k % int(self.control_hz) == 0:
                        writer.flush()
                data = self._align(log, raw_joint_t, raw_q, raw_tau, raw_human_t, raw_human, cam_t, cam_img,
                                   tac_t, tac_img, meta)
                if label is not None:
                    data.metadata.update(label(data))
                writer.write_episode(data)
        except (HardwareError, SimulationError) as exc:
            try:
                self.safe.estop()
            finally:
                self.safe.reset()
            return EpisodeResult(None, "aborted", f"{type(exc).__name__}: {exc}", len(log.t),
                                 time.perf_counter() - wall0)
        write_sidecar(directory, self.bounds)
        return EpisodeResult(path, "complete", "", n_steps, time.perf_counter() - wall0)

    # -------------------------------------------------------------- alignment
    def _align(self, log, raw_joint_t, raw_q, raw_tau, raw_human_t, raw_human, cam_t, cam_img, tac_t, tac_img, meta):
        t = np.asarray(log.t)
        dof = self.hand.dof
        if raw_joint_t:
            jt = np.concatenate(raw_joint_t)
            q = np.concatenate(raw_q)
            tau = np.concatenate(raw_tau)
            joint_pos = np.stack([np.interp(t, jt, q[:, j]) for j in range(dof)], axis=1)
            joint_tau = np.stack([np.interp(t, jt, tau[:, j]) for j in range(dof)], axis=1)
        else:
            raise HardwareError("no joint states were received during the episode")
        joint_pos = np.clip(joint_pos, self.bounds.lower, self.bounds.upper)
        ht = np.asarray(raw_human_t)
        hv = np.stack(raw_human)
        human = np.stack([np.interp(t, ht, hv[:, i]) for i in range(hv.shape[1])], axis=1)
        images = {c: _latest_at(t, np.asarray(cam_t[c]), cam_img[c]) for c in cam_t if cam_img[c]}
        tactile = {}
        for f in tac_t:
            if not tac_img[f]:
                continue
            tactile[f] = _latest_at(t, np.asarray(tac_t[f]), tac_img[f])
        extras = {
            "phase": np.array([PHASES.index(p) if p in PHASES else -1 for p in log.phase], np.int8),
            "root_pos": np.asarray(log.root_pos, np.float32),
            "human_wrist": human[:, 75:82].astype(np.float32),
            "raw/joint_t": np.concatenate(raw_joint_t),
            "raw/joint_position": np.concatenate(raw_q).astype(np.float32),
            "raw/human_t": ht,
        }
        for f in tac_t:
            extras[f"raw/tactile_t/{f}"] = np.asarray(tac_t[f], np.float64)
        for c in cam_t:
            extras[f"raw/camera_t/{c}"] = np.asarray(cam_t[c], np.float64)
        if log.contacts:
            extras["finger_contact"] = np.asarray(log.contacts, np.uint8)
            extras["palm_contact"] = np.asarray(log.palm, np.uint8)
            extras["object_pos"] = np.asarray(log.object_pos, np.float32)
        meta = {**meta, "fingers": list(self.fingers), "phases": list(PHASES),
                "rates_hz": {"control": self.control_hz, "camera": self.camera_fps, "tactile": self.tactile_fps,
                             "joint_state": _mean_rate(extras["raw/joint_t"]), "human_pose": _mean_rate(ht)}}
        return EpisodeData(
            timestamps=t, joint_positions=joint_pos, joint_torques=joint_tau,
            actions=np.clip(np.asarray(log.action), self.bounds.lower, self.bounds.upper),
            metadata=meta, images=images, tactile=tactile,
            human_keypoints=human[:, :75].reshape(len(t), 25, 3), residual_mm=np.asarray(log.residual),
            extras=extras)


def _mean_rate(t: np.ndarray) -> float | None:
    """Average sample rate of a timestamp stream (Hz)."""
    return float((len(t) - 1) / (t[-1] - t[0])) if len(t) > 1 and t[-1] > t[0] else None
