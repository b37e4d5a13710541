"""Episode QA: the first seed's filters plus grasp stability and smoothness, with reasons.

Rejected when any of (thresholds from ``real_finetune/qa/<name>.yaml``):
- retargeting residual > 5 mm at any step
- fewer than 3 fingers in contact during the stable grasp phase (fewer for grasp types that
  use fewer fingers: a tip pinch is thumb + index); for a type whose Feix opposition is the
  palm (the power wraps) in an episode that records palm contact (``extras/palm_contact``),
  fewer than 2 contact groups, the palm counted as one (a marker in a small-diameter wrap
  bears on the palm and the thumb while the other fingers close around it a millimetre off)
- a joint-velocity spike > 5 rad/s (raw 100 Hz joint stream, differenced over 30 ms)
- tactile dropout > 2 % of the frames of any sensor
- the grasp not held (required contacts) for ≥ 2 s
- mean jerk above the smoothness threshold
Task success (object lifted / goal reached) is reported, and stratified per operator, object,
grasp type and (operator, object), but it is the label, not a filter.
"""

from __future__ import annotations

import json
import os
import time
from collections import defaultdict
from pathlib import Path

import h5py
import numpy as np

from dexfactory.data.episodes import check_episode, list_episodes, list_incomplete, read_sidecar
from dexfactory.errors import DataError
from dexfactory.real.profiles import QAThresholds


DIGITS = ("thumb", "index", "middle", "ring", "little")     # Feix virtual-finger digits 1-5


def grasp_fingers(grasp) -> tuple[str, ...]:
    """Finger names (thumb included, palm not) that a grasp type's virtual fingers use.

    Args:
      grasp: Feix id or name.

    Returns:
      e.g. ``("thumb", "index", "middle")`` for a tripod (virtual fingers 1 and 2-3).
    """
    from dexfactory.taxonomy import grasp_type  # noqa: PLC0415

    out: list[str] = []
    for vf in grasp_type(grasp).virtual_fingers:
        if vf == "palm":
            continue
        lo, _, hi = vf.partition("-")
        out += DIGITS[int(lo) - 1: int(hi or lo)]
    return tuple(out)


def required_fingers(grasp, default: int = 3) -> int:
    """Fingers (thumb included, palm not) a grasp type uses, capped at the seed's 3.

    Args:
      grasp: Feix id or name (an unknown label gets ``default``).
      default: the cap, ``min_finger_contacts``.

    Returns:
      The number of fingers that must touch.
    """
    try:
        n = len(grasp_fingers(grasp))
    except Exception:  # noqa: BLE001 - an unknown label falls back to the seed's rule
        return default
    return max(1, min(default, n))


def palm_opposition(grasp) -> bool:
    """Whether a grasp type's virtual fingers include the palm (Feix palm opposition: the wraps).

    Args:
      grasp: Feix id or name.

    Returns:
      True for palm-opposition types; False for pad/side types and unknown labels.
    """
    from dexfactory.taxonomy import grasp_type  # noqa: PLC0415

    try:
        return "palm" in grasp_type(grasp).virtual_fingers
    except Exception:  # noqa: BLE001 - an unknown label keeps the finger rule
        return False


def required_contacts(grasp, thresholds: QAThresholds, palm_recorded: bool) -> tuple[int, bool]:
    """Contact groups a stable grasp of this type needs, and whether the palm is one of them.

    The palm is virtual finger 1 of a palm-opposition type, so where the episode records palm
    contact it counts as a group and the type needs ``min_palm_grasp_contacts`` groups (the
    palm against the digits); otherwise ``required_fingers`` fingers.

    Args:
      grasp: Feix id or name.
      thresholds: the QA thresholds (``min_finger_contacts``, ``min_palm_grasp_contacts``).
      palm_recorded: the episode holds ``extras/palm_contact``.

    Returns:
      (groups required, palm counted).
    """
    if palm_recorded and palm_opposition(grasp):
        return thresholds.min_palm_grasp_contacts, True
    return required_fingers(grasp, thresholds.min_finger_contacts), False


def windowed_velocity(q: np.ndarray, t: np.ndarray, window_s: float) -> tuple[np.ndarray, np.ndarray]:
    """|joint velocity| as the position change over ``window_s`` (at least one sample), and its times.

    Differencing single 100 Hz encoder samples turns 4 mrad of noise into ~2.5 rad/s peaks, so a
    finger moving at the 3 rad/s safety limit reads as a 5 rad/s "spike"; over 30 ms the noise
    is ~0.19 rad/s while a glitch or a finger snapping shut (tens of ms) still shows.

    Args:
      q: (n, dof) joint positions.
      t: (n,) timestamps, s (need not be evenly spaced).
      window_s: span of each difference, s; 0 = consecutive samples.

    Returns:
      (|velocity| (m, dof), times (m,)) with each velocity stamped at its window's end.
    """
    q, t = np.asarray(q, float), np.asarray(t, float)
    if len(t) < 2:
        return np.zeros((0, q.shape[1] if q.ndim == 2 else 0)), np.zeros(0)
    k = max(1, int(round(window_s / float(np.median(np.diff(t)))))) if window_s > 0 else 1
    k = min(k, len(t) - 1)
    vel = np.abs(q[k:] - q[:-k]) / np.maximum(t[k:] - t[:-k], 1e-6)[:, None]
    return vel, t[k:]


def _fill_gaps(flags: np.ndarray, max_gap: int) -> np.ndarray:
    """Close runs of False no longer than ``max_gap`` between Trues (contact flicker at a boundary)."""
    flags = np.asarray(flags, bool).copy()
    idx = np.flatnonzero(flags)
    for a, b in zip(idx[:-1], idx[1:]):
        if 1 < b - a <= max_gap + 1:
            flags[a:b] = True
    return flags


def _longest_run(flags: np.ndarray) -> int:
    best = cur = 0
    for f in flags:
        cur = cur + 1 if f else 0
        best = max(best, cur)
    return best


def qa_episode(path: str | Path, thresholds: QAThresholds = QAThresholds()) -> dict:
    """QA record of one episode file: metrics, ``accepted`` and the list of ``reasons``."""
    path = Path(path)
    problems = check_episode(path)
    base = {"episode_id": path.stem, "path": str(path)}
    if problems:
        return {**base, "accepted": False, "schema_ok": False, "reasons": [f"schema: {p}" for p in problems],
                "grasp_type": -1, "object_category": "?", "metrics": {}}
    reasons: list[str] = []
    with h5py.File(path, "r") as f:
        meta = json.loads(f["metadata"][()])
        t = f["timestamps"][()]
        dt = float(np.median(np.diff(t))) if len(t) > 1 else 0.05
        bounds = read_sidecar(path.parent)
        q = bounds.denormalize(f["observations/joint_positions"][()])
        residual = f["retarget/residual_mm"][()] if "retarget/residual_mm" in f else np.zeros(len(t))
        phase = f["extras/phase"][()] if "extras/phase" in f else np.full(len(t), -1)
        phases = meta.get("phases", [])
        contact_cols = f["extras/finger_contact"][()].astype(bool) if "extras/finger_contact" in f else None
        palm_col = f["extras/palm_contact"][()].astype(bool) if "extras/palm_contact" in f else None
        tactile = {k: v[()] for k, v in f["observations/tactile"].items()}
        raw_q = f["extras/raw/joint_position"][()] if "extras/raw/joint_position" in f else None
        raw_t = f["extras/raw/joint_t"][()] if "extras/raw/joint_t" in f else None
        raw_tac = {}
        if "raw/tactile" in f:
            for finger, grp in f["raw/tactile"].items():
                raw_tac[finger] = (grp["t"][()], grp["values"][()])
        tactile_t = {k.split("/")[-1]: f[f"extras/raw/tactile_t/{k}"][()] for k in
                     (f["extras/raw/tactile_t"].keys() if "extras/raw/tactile_t" in f else [])}
    fingers = meta.get("fingers", [])
    # ---- residual
    worst = int(np.argmax(residual)) if len(residual) else 0
    max_res = float(residual[worst]) if len(residual) else 0.0
    if max_res > thresholds.max_residual_mm:
        reasons.append(f"retargeting residual {max_res:.1f} mm > {thresholds.max_residual_mm:g} mm "
                       f"at step {worst} (t={t[worst]:.2f} s)")
    # ---- contacts in the stable grasp phase: physics/torque contacts where recorded, else tactile
    per_step = np.zeros((len(t), 0), bool)
    if contact_cols is not None:
        per_step = contact_cols
    level = thresholds.contact_depth_m / 0.003 * 255.0    # uint8 tactile scale: 255 = pad thickness (3 mm)
    if tactile:
        tac = np.stack([(img.reshape(len(t), -1) > level).any(axis=1) for img in tactile.values()], axis=1)
        if contact_cols is not None and fingers:
            idx = [fingers.index(k) for k in tactile if k in fingers]
            merged = per_step.copy()
            merged[:, idx] |= tac[:, : len(idx)]
            per_step = merged
        else:
            per_step = tac
    need, with_palm = required_contacts(meta.get("grasp_type"), thresholds, palm_col is not None)
    n_contacts = per_step.sum(axis=1) if per_step.size else np.zeros(len(t), int)
    if with_palm:
        n_contacts = n_contacts + palm_col.reshape(-1)[: len(n_contacts)]
    what = "finger + palm" if with_palm else "finger"
    stable_ids = [phases.index(p) for p in thresholds.stable_phases if p in phases]
    stable = np.isin(phase, stable_ids) if stable_ids else np.ones(len(t), bool)
    max_stable_contacts = int(n_contacts[stable].max()) if stable.any() else 0
    if max_stable_contacts < need:
        reasons.append(f"only {max_stable_contacts} {what} contacts in the stable grasp phase (< {need})")
    gap = int(round(thresholds.contact_gap_s / dt))
    held_s = _longest_run(_fill_gaps((n_contacts >= need) & stable, gap)) * dt
    # dt is a median of float timestamps: 40 steps of it at 20 Hz read 1.9999999999999973 s
    if held_s < thresholds.min_stable_grasp_s - 1e-6:
        reasons.append(f"grasp held {held_s:.2f} s with >= {need} contacts (< {thresholds.min_stable_grasp_s:g} s)")
    # ---- joint velocity spikes (raw 100 Hz stream where present)
    if raw_q is not None and raw_t is not None and len(raw_t) > 1:
        vel, vt = windowed_velocity(raw_q, raw_t, thresholds.velocity_window_s)
    else:
        vel, vt = windowed_velocity(q, t, thresholds.velocity_window_s)
    max_vel = float(vel.max()) if vel.size else 0.0
    if max_vel > thresholds.max_joint_velocity:
        i, j = np.unravel_index(int(np.argmax(vel)), vel.shape)
        reasons.append(f"joint velocity spike {max_vel:.1f} rad/s > {thresholds.max_joint_velocity:g} rad/s "
                       f"on {bounds.joint_names[j]} at t={vt[i]:.2f} s")
    # ---- tactile dropout and health
    dropout, health = {}, {}
    expected_fps = float(meta.get("rates_hz", {}).get("tactile") or 30.0)
    span = float(t[-1] - t[0]) if len(t) else 0.0
    for finger in sorted(set(tactile) | set(tactile_t)):
        ts = tactile_t.get(finger, raw_tac.get(finger, (np.zeros(0), None))[0])
        expected = int(np.floor(span * expected_fps + 1e-6)) + 1     # frames due between first and last tick
        dropout[finger] = float(max(0.0, 1.0 - len(ts) / expected))
        if dropout[finger] > thresholds.max_tactile_dropout:
            reasons.append(f"tactile dropout on {finger}: {100 * dropout[finger]:.1f}% of frames "
                           f"(> {100 * thresholds.max_tactile_dropout:g}%)")
        if finger in raw_tac and len(raw_tac[finger][0]) > 1:
            health[finger] = _health(raw_tac[finger][1], raw_tac[finger][0], expected_fps)
    # ---- smoothness
    jerk = np.abs(np.diff(q, n=3, axis=0)) / dt ** 3 if len(q) > 3 else np.zeros((0,))
    mean_jerk = float(jerk.mean()) if jerk.size else 0.0
    if mean_jerk > thresholds.max_mean_jerk:
        reasons.append(f"trajectory not smooth: mean jerk {mean_jerk:.0f} rad/s^3 > {thresholds.max_mean_jerk:g}")
    metrics = {"max_residual_mm": max_res, "mean_residual_mm": float(np.mean(residual)) if len(residual) else 0.0,
               "max_stable_contacts": max_stable_contacts, "required_contacts": need, "palm_counted": with_palm, "grasp_held_s": held_s,
               "max_joint_velocity": max_vel, "tactile_dropout": dropout, "mean_jerk": mean_jerk,
               "object_lift_m": meta.get("object_lift_m")}
    return {**base, "accepted": not reasons, "schema_ok": True, "reasons": reasons, "metrics": metrics,
            "tactile_health": health, "success": bool(meta.get("success")), "grasp_type": meta.get("grasp_type"),
            "grasp_name": meta.get("grasp_name", str(meta.get("grasp_type"))), "object_id": meta.get("object_id"),
            "object_category": meta.get("object_category", "?"), "operator_id": meta.get("operator_id"),
            "practice": bool(meta.get("practice")), "n_steps": int(len(t))}


def _health(frames, timestamps, fps) -> dict:
    """Flat-line / saturation / dropout features of a raw tactile stream (tactile team's checker)."""
    from dexfactory.tactile.health import sensor_health  # noqa: PLC0415

    h = sensor_health(frames, timestamps, fps)
    return {"healthy": bool(h.healthy), "dropout_fraction": float(h.dropout_fraction), "flat_line": bool(h.flat_line),
            "saturation_fraction": float(h.saturation_fraction), "reasons": list(h.reasons)}


def _rate(records, key) -> dict:
    groups = defaultdict(list)
    for r in records:
        groups[key(r)].append(r)
    return {str(k): {"n": len(v), "accepted": sum(r["accepted"] for r in v),
                     "success": sum(r.get("success", False) for r in v),
                     "success_rate": sum(r.get("success", False) for r in v) / len(v)} for k, v in sorted(groups.items(), key=lambda kv: str(kv[0]))}


def qa_directory(directory: str | Path, thresholds: QAThresholds = QAThresholds(), write: bool = True) -> dict:
    """QA every complete episode of ``directory``; write ``qa_report.json`` (atomically) and return it."""
    t0 = time.perf_counter()
    directory = Path(directory)
    if not directory.is_dir():
        raise DataError(f"{directory}: no such episodes directory; pass the --out of `dexfactory real collect`")
    records = [qa_episode(p, thresholds) for p in list_episodes(directory)]
    records = [r for r in records if not r.get("practice")]
    incomplete = [p.name for p in list_incomplete(directory)]
    accepted = sum(r["accepted"] for r in records)
    reasons = defaultdict(int)
    for r in records:
        for why in r["reasons"]:
            reasons[why.split(" ")[0] + " " + why.split(" ")[1]] += 1
    report = {
        "directory": str(directory), "thresholds": thresholds.model_dump(),
        "summary": {"episodes": len(records), "accepted": accepted, "rejected": len(records) - accepted,
                    "rejected_fraction": (len(records) - accepted) / len(records) if records else 0.0,
                    "incomplete_files": len(incomplete), "schema_failures": sum(not r["schema_ok"] for r in records),
                    "success": sum(r.get("success", False) for r in records),
                    "reason_counts": dict(reasons), "qa_wall_s": time.perf_counter() - t0},
        "incomplete": incomplete,
        "by_operator": _rate(records, lambda r: r.get("operator_id")),
        "by_object": _rate(records, lambda r: r.get("object_id")),
        "by_grasp_type": _rate(records, lambda r: r.get("grasp_name")),
        "by_operator_object": _rate(records, lambda r: f"{r.get('operator_id')}/{r.get('object_id')}"),
        "episodes": records,
    }
    if write:
        tmp = directory / "qa_report.json.partial"
        tmp.write_text(json.dumps(report, indent=1, default=float))
        os.replace(tmp, directory / "qa_report.json")
    return report
