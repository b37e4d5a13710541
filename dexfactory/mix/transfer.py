"""Transfer evaluation: replay a synthesis job's grasps on a station and record each as a real-side trial.

The station is the real module's sim stand-in (:class:`dexfactory.real.sim.SimRig`, physics and
sensors per a reality profile) driven only through the driver protocol (``real/interfaces.py``)
behind the safety layer (:class:`dexfactory.real.safety.SafeHand`), as a real hand would be. A
trial mirrors the validation protocol with the station's own means: a fixture carries the
object's weight while the hand closes pregrasp -> grasp -> squeeze on validation's ramps and
timing (one command per physics step where the driver's rate allows), then lets go, and the
station is turned so that the object's weight (0.98 N on the protocol's 0.1 kg, where the
protocol pushes 1 N) pulls along each of the six directions in turn for the
protocol's push time. Success: the object stays within the protocol's translation and rotation
limits in all six. The gravity-down run is also written as an episode (``data/episodes.py``)
and put through the real module's QA.
"""

from __future__ import annotations

import json
import os
import zlib
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from dexfactory.errors import ConfigError, DataError, SimulationError
from dexfactory.yamlconfig import read_json_lines

TRIALS = "trials.jsonl"
# the gravity-down run (the last protocol direction, -z) is the one recorded as an episode
EPISODE_DIRECTION = 5


@dataclass(frozen=True)
class TrialGrasp:
    """One grasp to replay (object frame), with what sim said about it."""

    trial_id: str
    hand: str
    object_id: str
    object_category: str
    object_scale: float
    grasp_type: int
    root_pos: np.ndarray
    root_quat: np.ndarray
    pregrasp_q: np.ndarray
    grasp_q: np.ndarray
    squeeze_q: np.ndarray
    sim_success: bool
    sim_soft: float
    source: str                 # job directory and row


def sample_grasps(job: str | Path, per_type: int, *, seed: int = 0, types=None, validated_only: bool = False,
                  exclude: set[int] | None = None, cells: dict | None = None, policy: str | None = None,
                  trials: list[dict] | None = None) -> list[TrialGrasp]:
    """A stratified sample of a synthesis job's grasps: ``per_type`` of every grasp type, or ``cells``.

    Args:
      job: a synthesis job directory (or one shard), read with ``dexfactory.data.open_grasps``.
      per_type: grasps drawn per type (all of a type that has fewer).
      seed: sampling seed (same seed, same sample).
      types: optional Feix ids/names to keep.
      validated_only: draw only grasps that passed validation (sim success 1 by construction).
      exclude: job rows never drawn (grasps already tried).
      cells: ``{(type, category or None): n}`` instead of ``per_type`` (a session plan's demos).
      policy: ``None`` draws at random; ``sim`` or ``hybrid`` takes the best-ranked grasps
        (:func:`dexfactory.mix.select.rank`, ``hybrid`` with ``trials``).
      trials: real-side trials the ``hybrid`` policy ranks with.

    Returns:
      The grasps, ordered by type then draw.
    """
    from dexfactory.data import open_grasps  # noqa: PLC0415
    from dexfactory.taxonomy import grasp_type as lookup  # noqa: PLC0415

    table = open_grasps(job)
    if len(table) == 0:
        raise DataError(f"{job}: the job holds no grasps to replay")
    rng = np.random.default_rng(seed)
    gtype = table["grasp_type"].astype(int)
    cat = np.asarray(table["object_category"]).astype(str)
    keep = np.ones(len(table), bool)
    if types is not None:
        keep &= np.isin(gtype, sorted({lookup(int(v) if str(v).isdigit() else v).id for v in
                                       (types if isinstance(types, (list, tuple, set)) else [types])}))
    if validated_only or policy is not None:
        keep &= table["success"].astype(bool)
    if exclude:
        keep[np.fromiter(exclude, int)] = False
    soft = table["soft_success"] if "soft_success" in table else table["success"].astype(float)
    if cells is None:
        cells = {(int(t), None): per_type for t in sorted(set(gtype[keep].tolist()))}
    out = []
    for (t, c), n in sorted(cells.items(), key=lambda kv: (kv[0][0], str(kv[0][1]))):
        rows = np.flatnonzero(keep & (gtype == t) & ((cat == c) if c is not None else True))
        if n <= 0 or len(rows) == 0:
            continue
        if policy is None:
            pick = np.sort(rng.choice(rows, size=min(n, len(rows)), replace=False))
        else:
            from dexfactory.mix.select import rank  # noqa: PLC0415

            scores = rank(job, rows, policy, trials, seed=seed)
            pick = rows[np.argsort(-scores)[:n]]
        keep[pick] = False                  # a grasp is drawn once even if two cells overlap
        for i in pick:
            out.append(TrialGrasp(
                trial_id=f"{Path(job).name}-{int(i):06d}", hand=str(table["hand"][i]),
                object_id=str(table["object_id"][i]), object_category=str(table["object_category"][i]),
                object_scale=float(table["object_scale"][i]), grasp_type=int(t),
                root_pos=np.asarray(table["root_pos"][i], float), root_quat=np.asarray(table["root_quat"][i], float),
                pregrasp_q=np.asarray(table["pregrasp_q"][i], float), grasp_q=np.asarray(table["grasp_q"][i], float),
                squeeze_q=np.asarray(table["squeeze_q"][i], float), sim_success=bool(table["success"][i]),
                sim_soft=float(soft[i]), source=f"{Path(job).resolve()}#{int(i)}"))
    if not out:
        raise DataError(f"{job}: no grasps to replay (types={types}, validated_only={validated_only}, "
                        f"{len(exclude or ())} excluded)")
    return out


def plan_cells(plan_path: str | Path) -> dict:
    """``{(type, category): demos}`` of a session plan's production demos (``dexfactory allocate`` output)."""
    from dexfactory.real.sessions import SessionPlan  # noqa: PLC0415

    cells: dict = {}
    for d in SessionPlan.load(plan_path).production_demos:
        cells[(int(d.grasp_type), d.object_category)] = cells.get((int(d.grasp_type), d.object_category), 0) + 1
    return cells


def tried_rows(dirs, job: str | Path) -> set[int]:
    """Rows of ``job`` already replayed in the transfer directories ``dirs``."""
    root = str(Path(job).resolve())
    rows = set()
    for d in dirs:
        for t in read_trials(d):
            path, _, row = str(t.get("source") or "").rpartition("#")
            if path == root:
                rows.add(int(row))
    return rows


def _rot_deg(q0: np.ndarray, q1: np.ndarray) -> float:
    return float(np.degrees(2.0 * np.arccos(np.clip(abs(float(np.dot(q0, q1))), 0.0, 1.0))))


def _targets(g: TrialGrasp, t: float, t_close: float, t_squeeze: float) -> np.ndarray:
    """The protocol's linear ramps pregrasp -> grasp -> squeeze, then hold the squeeze."""
    if t <= t_close:
        return g.pregrasp_q + (g.grasp_q - g.pregrasp_q) * (t / t_close)
    if t <= t_close + t_squeeze:
        return g.grasp_q + (g.squeeze_q - g.grasp_q) * ((t - t_close) / t_squeeze)
    return g.squeeze_q


def replay_rate(profile, protocol) -> float:
    """Command rate (Hz) of a replay: one target per physics step of the protocol, as validation
    ramps its controls, or the driver's native rate where that is slower.

    A replay is a planned trajectory, so it streams at the driver's rate, not at the teleop
    loop's ``control_hz`` (the retargeter's rate): held for 50 ms, a 20 Hz target steps a
    closing finger by ~0.1 rad at once where validation's ramp moves it ~0.02 rad a step.

    Args:
      profile: the station's ``HardwareProfile`` (``native_control_hz``).
      protocol: the ``ValidationProtocol`` (its physics time step).

    Returns:
      Commands per second.
    """
    return min(float(profile.native_control_hz), 1.0 / protocol.physics.timestep)


def replay_times(protocol) -> tuple[float, float]:
    """Durations (s) of the close and squeeze ramps: the protocol's, as validation ran them."""
    dt = protocol.physics.timestep
    return protocol.grasp_steps * dt, protocol.squeeze_steps * dt


def replay_velocity(g: TrialGrasp, protocol) -> float:
    """The fastest joint speed (rad/s) the protocol's ramps ask of ``g``'s targets.

    Args:
      g: the grasp.
      protocol: the ``ValidationProtocol`` whose ramp durations apply.

    Returns:
      max over joints and both ramps of |target change| / ramp time.
    """
    t_close, t_squeeze = replay_times(protocol)
    return max(float(np.abs(g.grasp_q - g.pregrasp_q).max()) / t_close,
               float(np.abs(g.squeeze_q - g.grasp_q).max()) / t_squeeze)


def replay_limits(limits, g: TrialGrasp, protocol):
    """The safety limits a replay of ``g`` runs under: the station's, with the velocity limit
    raised to what the protocol's ramps ask where they ask more.

    The velocity limit catches glitches in a streamed teleoperation target; a replay's targets
    are known before it starts, and a finger held back to the limit closes late: a light object
    drifts on (or is pushed by) the earlier fingers for longer than validation let it. The trial
    row records the speed (``replay_velocity``) so a station whose hand cannot move that fast
    can be told apart.

    Args:
      limits: the station's ``SafetyLimits``.
      g: the grasp.
      protocol: the ``ValidationProtocol``.

    Returns:
      ``SafetyLimits`` (``limits`` itself when the ramps are within its velocity limit).
    """
    need = replay_velocity(g, protocol) * (1.0 + 1e-6)
    return limits if need <= limits.max_velocity else replace(limits, max_velocity=need)


def clamped_deg(g: TrialGrasp, limits) -> float:
    """How far (deg) the grasp's close and squeeze targets lie outside the station's safe range.

    The safety layer clamps them there, so a grasp validated at the full joint range arrives
    this much short; a pinch that needs its last degrees of squeeze then slips.

    Args:
      g: the grasp.
      limits: the station's ``SafetyLimits`` (``safe_lower``/``safe_upper``, rad).

    Returns:
      The largest excess over joints and both targets, degrees (0 when all are inside).
    """
    q = np.stack([g.grasp_q, g.squeeze_q])
    excess = np.maximum(limits.safe_lower - q, 0.0) + np.maximum(q - limits.safe_upper, 0.0)
    return float(np.degrees(excess.max()))


def run_direction(rig, g: TrialGrasp, direction: np.ndarray, protocol, control_hz: float, log: dict | None = None,
                  log_hz: float | None = None) -> dict:
    """Close the grasp in the fixture, let go, and hold with gravity along ``direction``.

    The targets are validation's: the protocol's ramps over its durations, each command the
    ramp's value at the end of the coming command period (validation's control during a step is
    the ramp at that step's end), through ``SafeHand`` with :func:`replay_limits`.

    Args:
      rig: the station (a ``SimRig`` built at the grasp's object and scale).
      g: the grasp.
      direction: unit vector, world frame (the object frame: the object starts unrotated).
      protocol: the ``ValidationProtocol`` whose ramps, push time, check interval and limits apply.
      control_hz: command rate of the replay (:func:`replay_rate`).
      log: if a dict, per-tick lists (t, q, tau, action, contacts, palm, object_pos, phase) are appended.
      log_hz: rate of the log's rows (the recorder's, e.g. the profile's ``control_hz``;
        default every command).

    Returns:
      ``{"held": bool, "disp": m, "rot_deg": deg, "diverged": bool}`` at the end of the hold (or the failing check).
    """
    from dexfactory.real.safety import SafeHand  # noqa: PLC0415

    dt = protocol.physics.timestep
    t_close, t_squeeze = replay_times(protocol)
    t_push, t_check = protocol.push_steps * dt, protocol.check_every * dt
    period = 1.0 / control_hz
    rest = rig.object_rest
    rig.reset(q0=g.pregrasp_q, wrist_pos=rest + g.root_pos, wrist_quat=g.root_quat)
    rig.set_gravity(direction)
    rig.support_object(True)
    safe = SafeHand(rig.driver, replay_limits(rig.limits, g, protocol), period)
    safe.start_episode()
    n_ticks = int(round((t_close + t_squeeze + t_push) * control_hz))
    every = max(1, int(round(t_check * control_hz)))
    release_k = int(round((t_close + t_squeeze) * control_hz))
    log_every = max(1, int(round(control_hz / log_hz))) if log_hz else 1
    # displacement from the object's start, as the protocol measures it
    p0, q0 = rig.object_pos(), rig.object_quat()
    disp = rot = 0.0
    held = True
    last, settled = None, 0
    latest = None                           # the last joint reading (they come at the driver's rate, not every tick)
    try:
        for k in range(n_ticks + 1):
            t = k * period
            rig.advance_to(t)
            states = safe.read_joint_states()
            latest = states[-1] if states else latest
            if k == release_k:
                rig.support_object(False)
            if k > release_k and (k - release_k) % every == 0:
                pos, quat = rig.object_pos(), rig.object_quat()
                disp, rot = float(np.linalg.norm(pos - p0)), _rot_deg(q0, quat)
                if not protocol.holds(disp, rot):
                    held = False
                elif protocol.settle_stop and last is not None:
                    # the protocol's settle stop: an object at rest under constant load stays at rest
                    still = (np.linalg.norm(pos - last[0]) < protocol.settle_speed * t_check
                             and _rot_deg(last[1], quat) < protocol.settle_spin_deg * t_check)
                    settled = settled + 1 if still else 0
                    if settled >= protocol.settle_checks:
                        break
                last = (pos, quat)
            action = safe.send_targets(_targets(g, t + period, t_close, t_squeeze))
            if log is not None and latest is not None and k % log_every == 0:
                c = rig.finger_contacts()
                log["t"].append(t), log["q"].append(latest.position), log["tau"].append(latest.torque)
                log["action"].append(action), log["contacts"].append([c[f] for f in rig.fingers])
                log["palm"].append(c["palm"])
                log["object_pos"].append(rig.object_pos())
                log["phase"].append("pregrasp" if t <= t_close else "grasp" if k <= release_k else "hold")
            if not held:
                break
    except SimulationError:
        return {"held": False, "disp": float("nan"), "rot_deg": float("nan"), "diverged": True}
    finally:
        rig.set_gravity((0.0, 0.0, -1.0))
    return {"held": held, "disp": disp, "rot_deg": rot, "diverged": False}


def _write_episode(path: Path, log: dict, g: TrialGrasp, rig, meta: dict, bounds) -> Path:
    from dexfactory.data.episodes import EpisodeData, write_episode  # noqa: PLC0415
    from dexfactory.real.teleop import PHASES  # noqa: PLC0415

    t = np.asarray(log["t"], float)
    data = EpisodeData(
        timestamps=t, joint_positions=np.clip(np.asarray(log["q"]), bounds.lower, bounds.upper),
        joint_torques=np.asarray(log["tau"]),
        actions=np.clip(np.asarray(log["action"]), bounds.lower, bounds.upper), metadata=meta,
        # a replay has no operator (NaN hand pose) and no retargeting: targets are the grasp's joints
        human_keypoints=np.full((len(t), 25, 3), np.nan, np.float32), residual_mm=np.zeros(len(t)),
        extras={"phase": np.array([PHASES.index(p) for p in log["phase"]], np.int8),
                "finger_contact": np.asarray(log["contacts"], np.uint8),
                "palm_contact": np.asarray(log["palm"], np.uint8),
                "object_pos": np.asarray(log["object_pos"], np.float32)})
    return write_episode(path, data, bounds)


class Station:
    """The sim stand-in as a transfer-evaluation station: one rig per (object, scale), reused."""

    def __init__(self, hardware="sim", reality="default", qa="default", protocol=None):
        from dexfactory.real.profiles import HardwareProfile, QAThresholds, RealityProfile, load_hardware, load_qa, load_reality  # noqa: PLC0415
        from dexfactory.scene.hands import load_hand  # noqa: PLC0415
        from dexfactory.validate.disturbance import ValidationProtocol  # noqa: PLC0415

        self.profile = hardware if isinstance(hardware, HardwareProfile) else load_hardware(hardware)
        self.reality = reality if isinstance(reality, RealityProfile) else load_reality(reality)
        self.qa = qa if isinstance(qa, QAThresholds) else load_qa(qa)
        self.protocol = protocol or ValidationProtocol()
        self.hand = load_hand(self.profile.hand)
        self._rigs: dict = {}

    def rig(self, g: TrialGrasp):
        from dexfactory.real.sim import SimRig  # noqa: PLC0415
        from dexfactory.scene.objects import get_object  # noqa: PLC0415

        key = (g.object_id, round(g.object_scale, 6))
        if key not in self._rigs:
            if len(self._rigs) >= 8:                       # bound memory on long sample lists
                self._rigs.pop(next(iter(self._rigs))).close()
            self._rigs[key] = SimRig(self.hand, get_object(g.object_id), self.profile, self.reality,
                                     scale=g.object_scale, cameras=False, tactile=False, table=False,
                                     timestep=self.protocol.physics.timestep)
        return self._rigs[key]

    def check(self, g: TrialGrasp) -> None:
        """Refuse a grasp of another hand than the station's (a ``ConfigError`` naming ``--hardware``)."""
        if g.hand != self.hand.name:
            raise ConfigError(f"grasp {g.trial_id} is for hand {g.hand!r} but hardware profile {self.profile.name!r} "
                              f"drives {self.hand.name!r}; pass --hardware with a profile for {g.hand!r} "
                              f"(e.g. sim_allegro for allegro)")

    def trial(self, g: TrialGrasp, episodes_dir: Path | None = None) -> dict:
        """Run one grasp in all six directions; returns the trial row (and writes its episode + QA).

        The trial's sensor noise is seeded by its id (``SimRig.reseed``): the row is the same
        whichever trials ran on the station before it (what ``transfer --ray`` relies on).
        """
        from dexfactory.data.episodes import NormBounds, write_sidecar  # noqa: PLC0415
        from dexfactory.real.qa import qa_episode  # noqa: PLC0415
        from dexfactory.taxonomy import grasp_type  # noqa: PLC0415
        from dexfactory.validate.disturbance import DIRECTIONS  # noqa: PLC0415

        self.check(g)
        rig = self.rig(g)
        rig.reseed(zlib.crc32(g.trial_id.encode()))
        rate = replay_rate(self.profile, self.protocol)
        disp, rot, fail = [], [], None
        log = None
        diverged = False
        for i, d in enumerate(DIRECTIONS):
            this_log = {k: [] for k in ("t", "q", "tau", "action", "contacts", "palm", "object_pos", "phase")} \
                if (episodes_dir is not None and i == EPISODE_DIRECTION) else None
            proto = self.protocol if this_log is None else self.protocol.model_copy(update={"settle_stop": False})
            r = run_direction(rig, g, d, proto, rate, this_log, log_hz=self.profile.control_hz)
            disp.append(r["disp"]), rot.append(r["rot_deg"])
            diverged |= r["diverged"]
            if this_log is not None:
                log = this_log
            if not r["held"] and fail is None:
                fail = i
        row = {"trial_id": g.trial_id, "kind": "replay", "hand": g.hand, "grasp_type": g.grasp_type,
               "grasp_name": grasp_type(g.grasp_type).name, "object_id": g.object_id,
               "object_category": g.object_category, "object_scale": g.object_scale,
               "sim_success": g.sim_success, "sim_soft": g.sim_soft, "real_success": fail is None,
               "fail_direction": fail, "disp": disp, "rot_deg": rot, "diverged": diverged,
               "station": f"sim:{self.profile.name}", "reality": self.reality.name, "source": g.source,
               "episode": None, "qa_accepted": None, "qa_reasons": [], "clamped_deg": clamped_deg(g, rig.limits),
               "replay_hz": rate, "replay_velocity": replay_velocity(g, self.protocol)}
        if log is not None and log["t"]:
            bounds = NormBounds.from_hand(self.hand)
            episodes_dir.mkdir(parents=True, exist_ok=True)
            path = episodes_dir / f"{g.trial_id}.h5"
            if path.exists():
                path.unlink()                  # a trial re-run after an interruption replaces its own episode
            meta = {"source": "real", "practice": False, "hand": self.hand.name, "grasp_type": g.grasp_type,
                    "grasp_name": row["grasp_name"], "object_id": g.object_id, "object_category": g.object_category,
                    "operator_id": "replay", "success": bool(row["real_success"]), "robot": row["station"],
                    "reality": self.reality.name, "trial_id": g.trial_id,
                    "control_hz": rate / max(1, int(round(rate / self.profile.control_hz))),
                    "sim_source": g.source, "fingers": list(rig.fingers), "phases": list(_phases())}
            _write_episode(path, log, g, rig, meta, bounds)
            write_sidecar(episodes_dir, bounds)
            qa = qa_episode(path, self.qa)
            row.update(episode=str(path), qa_accepted=bool(qa["accepted"]), qa_reasons=list(qa["reasons"]))
        return row

    def close(self):
        for r in self._rigs.values():
            r.close()
        self._rigs.clear()


def _phases():
    from dexfactory.real.teleop import PHASES  # noqa: PLC0415

    return PHASES


def read_trials(path: str | Path) -> list[dict]:
    """Trial rows of a transfer directory (``trials.jsonl``) or of a collection directory.

    A ``dexfactory real collect`` directory counts too: each QA-accepted episode is one trial of
    kind ``demo`` whose real success is the episode's task success (its sim columns are empty).
    """
    path = Path(path)
    f = path / TRIALS if path.is_dir() else path
    if f.name == TRIALS and f.exists():
        return read_json_lines(f, "trial row", "re-run `dexfactory transfer`")
    if path.is_dir() and ((path / "qa_report.json").exists() or (path / "session_plan.json").exists()):
        return demo_trials(path)
    raise DataError(f"{path}: neither a transfer directory ({TRIALS}) nor a collection directory "
                    f"(qa_report.json); pass the --out of `dexfactory transfer` or `dexfactory real collect`")


def demo_trials(directory: str | Path) -> list[dict]:
    """Trials of a collection directory: its QA-accepted episodes (QA is run if no report is there)."""
    from dexfactory.real.qa import qa_directory  # noqa: PLC0415

    directory = Path(directory)
    report_path = directory / "qa_report.json"
    report = json.loads(report_path.read_text()) if report_path.exists() else qa_directory(directory)
    hand = None
    side = directory / "normalization.json"
    if side.exists():
        hand = json.loads(side.read_text()).get("hand")
    rows = []
    for r in report["episodes"]:
        if not r.get("accepted"):
            continue
        rows.append({"trial_id": f"{directory.name}/{r['episode_id']}", "kind": "demo", "hand": hand,
                     "grasp_type": int(r["grasp_type"]), "grasp_name": r.get("grasp_name"),
                     "object_id": r.get("object_id"), "object_category": r.get("object_category"),
                     "sim_success": None, "sim_soft": None, "real_success": bool(r.get("success")),
                     "episode": r.get("path"), "qa_accepted": True, "qa_reasons": []})
    return rows


def run_transfer(job: str | Path, out: str | Path, *, per_type: int = 10, hardware="sim", reality="default",
                 qa="default", seed: int = 0, types=None, validated_only: bool = False, episodes: bool = True,
                 exclude: set[int] | None = None, cells: dict | None = None, policy: str | None = None,
                 trials: list[dict] | None = None, progress=None, ray: str | None = None,
                 notify=None) -> list[dict]:
    """Replay a stratified sample of ``job`` on the station; append each trial to ``out/trials.jsonl``.

    Resumable: trials already in ``trials.jsonl`` are kept and not run again. ``trials.parquet``
    (the same rows, columnar) is rewritten atomically at the end.

    Args:
      job: synthesis job directory.
      out: transfer directory (trials, ``episodes/``, ``transfer.json``); with ``ray``, on a
        filesystem every worker node sees (workers write the episodes).
      per_type: grasps per type.
      hardware, reality, qa: real-module profiles (names or paths).
      seed: sampling seed.
      types: optional type filter.
      validated_only: replay only validated grasps.
      episodes: write each trial's gravity-down run as an episode and QA it.
      exclude, cells, policy, trials: see :func:`sample_grasps` (a plan's cells, a selection policy).
      progress: optional callable ``(done, total, row)`` after each trial (``done`` counts the
        sample's trials in ``out``, earlier runs' included).
      ray: a Ray cluster address (``auto``, ``HOST:PORT``, ``local[:N]``): the trials run as
        work units on one station per CPU of the cluster (:mod:`dexfactory.mix.distributed`);
        the rows are those of the run without it, in the order units return.
      notify: ``notify(event, **info)``: with ``ray``, ``"cluster"`` once (workers, nodes, cpus, gpus).

    Returns:
      All trial rows of ``out``.
    """
    from dexfactory.data.episodes import NormBounds, write_sidecar  # noqa: PLC0415

    out = Path(out)
    station = Station(hardware, reality, qa)
    grasps = sample_grasps(job, per_type, seed=seed, types=types, validated_only=validated_only, exclude=exclude,
                           cells=cells, policy=policy, trials=trials)
    for g in grasps:  # every input before --out is touched
        station.check(g)
    if ray:  # and the cluster (no Ray, no cluster there, no matching token: one error)
        from dexfactory.cluster import connect  # noqa: PLC0415

        connect(ray)
    out.mkdir(parents=True, exist_ok=True)
    info = {"job": str(Path(job).resolve()), "per_type": per_type, "seed": seed, "hardware": station.profile.name,
            "reality": station.reality.model_dump(), "qa": station.qa.name, "validated_only": validated_only,
            "protocol": station.protocol.model_dump(), "n_grasps": len(grasps), "policy": policy,
            "cells": None if cells is None else [[t, c, n] for (t, c), n in cells.items()]}
    info_path = out / "transfer.json"
    if info_path.exists():
        old = json.loads(info_path.read_text())
        if {k: old.get(k) for k in ("job", "reality", "hardware", "seed")} != {k: info[k] for k in ("job", "reality", "hardware", "seed")}:
            raise DataError(f"{info_path}: this directory holds trials of another job/profile/seed; "
                            f"use a new --out (or delete {out})")
    _atomic_text(info_path, json.dumps(info, indent=1))
    trials_path = out / TRIALS
    done = {r["trial_id"] for r in read_trials(trials_path)} if trials_path.exists() else set()
    todo = [g for g in grasps if g.trial_id not in done]
    n_done = len(grasps) - len(todo)
    episodes_dir = out / "episodes" if episodes else None
    if episodes_dir is not None and todo:
        write_sidecar(episodes_dir, NormBounds.from_hand(station.hand))  # before any worker: they only compare
    pool = None
    if ray and todo:
        from dexfactory.mix.distributed import TransferPool  # noqa: PLC0415

        pool = TransferPool(ray, station.profile, station.reality, station.qa, notify=notify)
        if episodes_dir is not None:
            episodes_dir = episodes_dir.resolve()  # workers may run in another directory
    try:
        with trials_path.open("a") as fh:
            results = pool.run(todo, episodes_dir) if pool is not None else \
                ((g, station.trial(g, episodes_dir)) for g in todo)
            for _, row in results:
                fh.write(json.dumps(row, default=float) + "\n")
                fh.flush()
                n_done += 1
                if progress is not None:
                    progress(n_done, len(grasps), row)
    finally:
        station.close()
        if pool is not None:
            pool.close()
    rows = read_trials(trials_path)
    write_parquet(rows, out / "trials.parquet")
    return rows


def write_parquet(rows: list[dict], path: Path) -> Path:
    """The trial rows as one parquet table (list columns kept), written to a temp name and renamed."""
    import pyarrow as pa  # noqa: PLC0415
    import pyarrow.parquet as pq  # noqa: PLC0415

    keys = sorted({k for r in rows for k in r})
    table = pa.Table.from_pylist([{k: r.get(k) for k in keys} for r in rows])
    tmp = path.with_name(path.name + ".partial")
    pq.write_table(table, tmp)
    os.replace(tmp, path)
    return path


def _atomic_text(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".partial")
    tmp.write_text(text)
    os.replace(tmp, path)
