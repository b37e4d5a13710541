"""Run a collection session end to end: plan → (warm-up, production) episodes → QA → coverage.

``robot="sim"`` drives the MuJoCo stand-in (:class:`SimRig`) with the scripted operator; the
real stations use the same :class:`Recorder` with a :class:`WallClockStation` and a live
teleop source.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import mujoco
import numpy as np

from dexfactory.data.episodes import EpisodeData
from dexfactory.errors import ConfigError
from dexfactory.real.profiles import HardwareProfile, QAThresholds, RealityProfile, load_hardware, load_qa, load_reality
from dexfactory.real.recorder import EpisodeResult, Recorder
from dexfactory.real.retarget import Retargeter
from dexfactory.real.sessions import SessionPlan, coverage
from dexfactory.real.teleop import OPEN_POSE, PollingSource, ScriptedOperator, blend, grasp_posture

PALM_DOWN = np.diag([1.0, -1.0, -1.0])                        # wrist z (out of the palm) -> world -z
PALM_SIDE = np.column_stack([[0, -1, 0], [0, 0, -1], [1, 0, 0]]).astype(float)   # palm faces +x, thumb up


def _mat_quat(m: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(m, float).ravel())
    return q


def approach_pose(grasp, retargeter: Retargeter, operator: ScriptedOperator, rig, closure: float = 1.0):
    """Where the scripted operator puts the wrist: power grasps from the side, others from above,
    so that the object centre sits between the thumb and the opposing fingertips of the closed grasp."""
    from dexfactory.taxonomy import grasp_type  # noqa: PLC0415

    g = grasp_type(grasp)
    kp = operator.model.keypoints(blend(OPEN_POSE, grasp_posture(g.id), closure))
    retargeter.reset()
    for _ in range(8):
        _, _, q = retargeter.step(kp)
    tips, _ = retargeter.robot_points(q)
    th = retargeter.fingers.index("thumb")
    opposing = [i for i in range(len(tips)) if i != th]
    centre = 0.5 * (tips[th] + tips[opposing].mean(0))
    side = g.category == "power" and rig.obj.bounds(rig.scale)[1][2] * 2 > 0.06
    r_wrist = PALM_SIDE if side else PALM_DOWN
    r_root = r_wrist @ retargeter.calibration.rotation.T
    z = rig.object_rest[2]
    palm_r = np.asarray(retargeter.hand.config.palm_frame.pos)
    if side:
        # wrap: the palm rests against the object, the fingers close around it
        grasp_point = np.array([0.0, 0.0, max(z, 0.045)])
        normal = r_root @ np.array([0.0, 0.0, 1.0])
        half_width = float(np.abs(rig.obj.bounds(rig.scale)[:, 0]).max())
        root = grasp_point - normal * (half_width + 0.005) - r_root @ palm_r
    else:
        root = np.array([0.0, 0.0, z]) - r_root @ centre
    wrist = root - r_wrist @ operator.model.palm_center() + r_root @ palm_r
    retargeter.reset()
    return wrist, _mat_quat(r_wrist)


def sim_success(data: EpisodeData, lift_height: float) -> dict:
    """Task success in the twin: the object ends at least ``lift_height`` above where it started."""
    obj = data.extras.get("object_pos")
    if obj is None or len(obj) == 0:
        return {"success": False}
    dz = float(obj[-1, 2] - obj[0, 2])
    return {"success": bool(dz >= lift_height), "object_lift_m": dz}


@dataclass
class SessionResult:
    out_dir: str
    recorded: int
    practice: int
    aborted: int
    accepted: int
    rejected: int
    wall_s: float
    record_wall_s: float
    qa_wall_s: float
    qa_report: str
    coverage: list


def run_session(plan: SessionPlan, out_dir: str | Path, *, robot: str = "sim", operator: str = "scripted",
                hardware: str | Path | HardwareProfile = "sim", reality: str | Path | RealityProfile = "default",
                qa: str | Path | QAThresholds = "default", cameras: bool = True, seed: int = 0,
                operator_skill: dict[str, float] | None = None, noise_mm: float = 1.0, squeeze: float = 1.2,
                progress=None) -> SessionResult:
    """Record every demo of ``plan`` into ``out_dir`` (practice ones under ``practice/``), then QA and coverage."""
    from dexfactory.real.qa import qa_directory  # noqa: PLC0415
    from dexfactory.real.sim import SimRig  # noqa: PLC0415
    from dexfactory.scene.hands import load_hand  # noqa: PLC0415
    from dexfactory.scene.objects import get_object  # noqa: PLC0415

    if robot != "sim":
        raise ConfigError(f"--robot {robot!r}: only the simulated stand-in runs here; real stations need "
                          f"their drivers (dexfactory.real.adapters) and a live teleop source")
    if operator != "scripted":
        raise ConfigError(f"--operator {operator!r}: the sim session runs the scripted operator; "
                          f"record live operators with Recorder + VRStream/GloveSource")
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    plan.save(out_dir / "session_plan.json")
    profile = hardware if isinstance(hardware, HardwareProfile) else load_hardware(hardware)
    reality = reality if isinstance(reality, RealityProfile) else load_reality(reality)
    thresholds = qa if isinstance(qa, QAThresholds) else load_qa(qa)
    hand = load_hand(profile.hand)
    if plan.hand != profile.hand:
        raise ConfigError(f"session plan is for hand {plan.hand!r} but hardware profile {profile.name!r} "
                          f"drives {profile.hand!r}; pick a matching profile (e.g. --hardware sim_allegro)")
    retargeter = Retargeter(hand)
    operators: dict[str, ScriptedOperator] = {}
    rigs: dict[str, SimRig] = {}
    results: list[EpisodeResult] = []
    skills = operator_skill or {}
    calibrated_for = None
    for i, demo in enumerate(plan.demos):
        op = operators.get(demo.operator_id)
        if op is None:
            op = operators[demo.operator_id] = ScriptedOperator(
                demo.operator_id, skill=skills.get(demo.operator_id, 0.9), noise_mm=noise_mm, squeeze=squeeze,
                seed=seed + len(operators))
        if calibrated_for != demo.operator_id:        # per-operator calibration: open hand, fist, pinches
            retargeter.calibrate(op.open_keypoints(), op.calibration_keypoints())
            calibrated_for = demo.operator_id
        rig = rigs.get(demo.object_id)
        if rig is None:
            rig = rigs[demo.object_id] = SimRig(hand, get_object(demo.object_id), profile, reality, cameras=cameras)
        rig.reset()
        rec = Recorder(rig, retargeter, rig.limits, out_dir, control_hz=profile.control_hz,
                       camera_fps=profile.cameras[0].fps if profile.cameras else 30.0,
                       tactile_fps=profile.tactile.fps, human_model=op.model)
        wrist, quat = approach_pose(demo.grasp_type, retargeter, op, rig)
        frames, _ = op.episode(demo.grasp_type, wrist, rate_hz=60.0, wrist_quat=quat)
        meta = {"grasp_type": demo.grasp_type, "grasp_name": demo.grasp_name, "object_id": demo.object_id,
                "object_category": demo.object_category, "operator_id": demo.operator_id, "success": False,
                "session": plan.name, "block": demo.block, "robot": f"sim:{profile.name}",
                "reality": reality.name, "operator_video": None, "operator_skill": op.skill,
                "operator_fatigue": op.fatigue}
        res = rec.record(demo.episode_id, PollingSource(frames), meta, duration=op.script.duration,
                         phases=op.script.phase_at, practice=demo.practice,
                         label=lambda d: sim_success(d, thresholds.lift_height_m))
        results.append(res)
        if progress is not None:
            progress(i + 1, len(plan.demos), demo, res)
    for rig in rigs.values():
        rig.close()
    t_rec = time.perf_counter() - t0
    report = qa_directory(out_dir, thresholds)
    cov = coverage(report["episodes"], plan.split_targets)
    (out_dir / "coverage.json").write_text(json.dumps([asdict(c) for c in cov], indent=1))
    wall = time.perf_counter() - t0
    return SessionResult(str(out_dir), sum(r.status == "complete" for r in results),
                         sum(d.practice for d in plan.demos), sum(r.status == "aborted" for r in results),
                         report["summary"]["accepted"], report["summary"]["rejected"], wall, t_rec,
                         wall - t_rec, str(out_dir / "qa_report.json"), [asdict(c) for c in cov])


def run_qualification(operator: ScriptedOperator, out_dir: str | Path, *, test: str | Path = "qualification",
                      hardware: str | Path = "sim", reality: str | Path = "default", cameras: bool = False):
    """The standardised operator test on the stand-in: one grasp of the test's type on each of its
    10 objects (sizes from small to large); returns a :class:`Qualification` (> 85 % qualifies)."""
    from dexfactory.real.profiles import load_qualification  # noqa: PLC0415
    from dexfactory.real.sessions import qualify  # noqa: PLC0415
    from dexfactory.real.sim import SimRig  # noqa: PLC0415
    from dexfactory.scene.hands import load_hand  # noqa: PLC0415
    from dexfactory.scene.objects import load_object_set  # noqa: PLC0415
    from dexfactory.taxonomy import grasp_type  # noqa: PLC0415

    cfg = load_qualification(test)
    profile, reality_p = load_hardware(hardware), load_reality(reality)
    hand = load_hand(profile.hand)
    objects = sorted(load_object_set(cfg.object_set), key=lambda o: o.nominal_size)
    if len(objects) < cfg.n_objects:
        raise ConfigError(f"qualification {cfg.name!r}: object set {cfg.object_set!r} has only {len(objects)} objects")
    picks = [objects[int(round(i))] for i in np.linspace(0, len(objects) - 1, cfg.n_objects)]   # spread over sizes
    g = grasp_type(cfg.grasp_type)
    retargeter = Retargeter(hand)
    retargeter.calibrate(operator.open_keypoints(), operator.calibration_keypoints())
    outcomes = []
    for k, obj in enumerate(picks):
        rig = SimRig(hand, obj, profile, reality_p, cameras=cameras)
        rec = Recorder(rig, retargeter, rig.limits, Path(out_dir), control_hz=profile.control_hz,
                       human_model=operator.model)
        wrist, quat = approach_pose(g.id, retargeter, operator, rig)
        frames, _ = operator.episode(g.id, wrist, wrist_quat=quat)
        meta = {"grasp_type": g.id, "grasp_name": g.name, "object_id": obj.id, "object_category": obj.category,
                "operator_id": operator.operator_id, "success": False, "qualification": cfg.name}
        res = rec.record(f"qual-{operator.operator_id}-{k:02d}", PollingSource(frames), meta,
                         duration=operator.script.duration, phases=operator.script.phase_at,
                         label=lambda d: sim_success(d, load_qa().lift_height_m))
        rig.close()
        ok = False
        if res.status == "complete":
            import h5py  # noqa: PLC0415

            with h5py.File(res.path) as f:
                ok = bool(json.loads(f["metadata"][()])["success"])
        outcomes.append(ok)
    return qualify(operator.operator_id, outcomes, cfg.pass_rate, cfg.n_objects)
