"""Recorder on the sim stand-in (multi-rate capture, alignment, crash safety, practice mode) and QA."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

from dexfactory.data.episodes import (
    EpisodeData, EpisodeWriter, NormBounds, check_episode, list_episodes, list_incomplete, read_episode, write_sidecar,
)
from dexfactory.real.collect import approach_pose
from dexfactory.real.profiles import QAThresholds, load_hardware, load_reality
from dexfactory.real.qa import grasp_fingers, qa_directory, qa_episode, required_fingers, windowed_velocity
from dexfactory.real.recorder import Recorder
from dexfactory.real.retarget import Retargeter
from dexfactory.real.sim import SimRig
from dexfactory.real.teleop import PHASES, EpisodeScript, PollingSource, ScriptedOperator

SHORT = EpisodeScript(approach=0.3, pregrasp=0.2, grasp=0.4, hold=0.3, lift=0.5)


@pytest.fixture(scope="module")
def station():
    from dexfactory.scene.hands import load_hand
    from dexfactory.scene.objects import get_object

    hand = load_hand("leap")
    rig = SimRig(hand, get_object("cube_5cm"), load_hardware("sim"), load_reality("default"))
    r = Retargeter(hand)
    op = ScriptedOperator(noise_mm=1.0, script=SHORT, seed=0)
    r.calibrate(op.open_keypoints())
    yield rig, r, op
    rig.close()


def record(station, out, episode_id, practice=False, fail_after=None):
    rig, r, op = station
    rig.reset()
    wrist, quat = approach_pose("tripod", r, op, rig)
    frames, _ = op.episode("tripod", wrist, wrist_quat=quat)
    rec = Recorder(rig, r, rig.limits, out, human_model=op.model)
    rig.fail_after = fail_after
    meta = {"grasp_type": 14, "object_id": "cube_5cm", "object_category": "box", "operator_id": op.operator_id,
            "success": False}
    return rec.record(episode_id, PollingSource(frames), meta, duration=SHORT.duration, phases=SHORT.phase_at,
                      practice=practice)


def test_sim_episode_is_multi_rate_and_aligned(station, tmp_path):
    res = record(station, tmp_path, "ep-00000")
    assert res.status == "complete" and check_episode(res.path) == []
    ep = read_episode(res.path)
    T = int(round(SHORT.duration * 20))
    assert ep.joint_positions.shape == (T, 16) and np.allclose(np.diff(ep.timestamps), 0.05)
    rates = ep.metadata["rates_hz"]
    assert abs(rates["joint_state"] - 100) < 5 and abs(rates["human_pose"] - 60) < 1
    assert ep.images["overview"].shape == (T, 48, 64, 3) and ep.images["overview"].std() > 1.0
    assert set(ep.tactile) == {"thumb", "index", "middle"}
    with h5py.File(res.path) as f:
        n_tactile = f["raw/tactile/thumb/t"].shape[0]
        raw_t = f["extras/raw/joint_t"][()]
        raw_q = f["extras/raw/joint_position"][()]
    assert abs(n_tactile - SHORT.duration * 30) <= 3
    # joint positions on the 20 Hz timeline are the interpolated 100 Hz stream
    bounds = NormBounds.from_hand(station[0].hand)
    q = bounds.denormalize(ep.joint_positions)
    np.testing.assert_allclose(q[10, 3], np.interp(ep.timestamps[10], raw_t, raw_q[:, 3]), atol=1e-4)
    assert ep.human_keypoints.shape == (T, 25, 3) and ep.residual_mm.shape == (T,)
    assert ep.metadata["source"] == "real" and ep.metadata["practice"] is False


def test_driver_that_stops_answering_leaves_no_corrupt_file(station, tmp_path):
    res = record(station, tmp_path, "ep-00001", fail_after=0.6)
    assert res.status == "aborted" and "DriverTimeout" in res.reason
    assert list_episodes(tmp_path) == []
    (partial,) = list_incomplete(tmp_path)
    with h5py.File(partial) as f:
        assert f.attrs["complete"] == False  # noqa: E712 - numpy bool
        assert f["raw/joint_states/position/t"][-1] < 0.6 + 1e-6
    assert qa_directory(tmp_path)["summary"]["incomplete_files"] == 1


def test_practice_mode_stays_out_of_the_dataset(station, tmp_path):
    res = record(station, tmp_path, "practice-00000", practice=True)
    assert res.path.parent.name == "practice"
    assert list_episodes(tmp_path) == []
    assert json.loads(h5py.File(res.path)["metadata"][()])["practice"] is True


def test_reality_profile_makes_a_measurable_gap(leap):
    from dexfactory.scene.objects import get_object

    obj = get_object("cube_5cm")
    errors = {}
    for name in ("ideal", "default"):
        rig = SimRig(leap, obj, load_hardware("sim"), load_reality(name), cameras=False, tactile=False)
        target = 0.5 * (leap.safe_lower + leap.safe_upper)
        rig.command(target)
        # tracking error integrated over the move: at a single instant a stiff servo may be mid-overshoot
        err = []
        for t in np.arange(0.01, 0.151, 0.01):
            rig.advance_to(t)
            err.append(float(np.abs(rig.data.qpos[rig.scene.hand_qpos_adr] - target).mean()))
        errors[name] = float(np.mean(err))
    assert errors["default"] > errors["ideal"] * 1.05


# ------------------------------------------------------------------ QA on constructed episodes
def good_episode(tmp_path, leap, name="ep-1", **faults):
    """A clean 5.5 s episode (20 Hz) that passes every filter, then the requested faults."""
    script = EpisodeScript()
    T = int(round(script.duration * 20))
    t = np.arange(T) / 20.0
    bounds = NormBounds.from_hand(leap)
    mid = 0.5 * (leap.safe_lower + leap.safe_upper)
    q = mid + 0.2 * np.sin(t / script.duration * np.pi)[:, None]
    phase = np.array([PHASES.index(script.phase_at(x)) for x in t], np.int8)
    contacts = np.zeros((T, 4), np.uint8)
    contacts[phase >= PHASES.index("hold")] = 1
    residual = np.full(T, 1.0)
    raw_t = np.arange(int(script.duration * 100)) / 100.0
    raw_q = mid + 0.2 * np.sin(raw_t / script.duration * np.pi)[:, None]
    tac_t = np.arange(int(script.duration * 30)) / 30.0
    if "residual_spike" in faults:
        residual[40] = 9.0
    if "lost_contact" in faults:
        contacts[phase >= PHASES.index("hold")][:, :] = 1
        stable = np.flatnonzero(phase >= PHASES.index("hold"))
        contacts[stable[len(stable) // 2]:, 1:] = 0          # fingers lose the object half way
    if "held_exactly_2s" in faults:
        stable = np.flatnonzero(phase >= PHASES.index("hold"))
        contacts[stable[40]:] = 0                               # 40 steps at 20 Hz: the 2 s rule exactly
    if "velocity_spike" in faults:
        raw_q[300, 5] += 0.2                                    # 0.2 rad in 10 ms = 20 rad/s
    if "encoder_noise" in faults:
        # 4 mrad encoder noise (the default reality) on fingers moving at the 3 rad/s safety limit,
        # sampled like the twin's 100 Hz stream on 4 ms physics steps (8 / 12 ms apart)
        raw_t = np.concatenate([[0.0], np.cumsum(np.tile([0.008, 0.012], len(raw_t) // 2))])[: len(raw_t)]
        raw_q = mid + 0.8 * np.sin(raw_t * 3.0 / 0.8)[:, None]
        raw_q = raw_q + np.random.default_rng(0).normal(0, 0.004, raw_q.shape)
    if "tactile_dropout" in faults:
        tac_t = np.delete(tac_t, np.arange(20, 40))             # 20 of 165 frames lost
    meta = {"grasp_type": 14, "grasp_name": "Tripod", "object_id": "mug", "object_category": "mug",
            "operator_id": faults.get("operator", "op_a"), "success": faults.get("success", True),
            "source": "real", "practice": False, "fingers": list(leap.fingers), "phases": list(PHASES),
            "rates_hz": {"tactile": 30.0}}
    data = EpisodeData(t, q, np.zeros_like(q), q, meta, images={}, tactile={"thumb": np.zeros((T, 4, 4), np.uint8)},
                       human_keypoints=np.zeros((T, 25, 3)), residual_mm=residual,
                       extras={"phase": phase, "finger_contact": contacts, "raw/joint_t": raw_t,
                               "raw/joint_position": raw_q, "raw/tactile_t/thumb": tac_t})
    path = tmp_path / f"{name}.h5"
    with EpisodeWriter(path, bounds, {}) as w:
        w.append_raw("tactile/thumb", tac_t, np.full((len(tac_t), 4, 4), 7, np.uint8) + (np.arange(len(tac_t)) % 3)[:, None, None].astype(np.uint8))
        w.write_episode(data)
    write_sidecar(tmp_path, bounds)
    return path


def test_clean_episode_passes(tmp_path, leap):
    r = qa_episode(good_episode(tmp_path, leap))
    assert r["accepted"], r["reasons"]


@pytest.mark.parametrize("fault,expected", [
    ("residual_spike", "retargeting residual 9.0 mm > 5 mm at step 40"),
    ("lost_contact", "grasp held"),
    ("velocity_spike", "joint velocity spike"),
    ("tactile_dropout", "tactile dropout on thumb"),
])
def test_each_injected_fault_is_caught(tmp_path, leap, fault, expected):
    r = qa_episode(good_episode(tmp_path, leap, **{fault: True}))
    assert not r["accepted"]
    assert len(r["reasons"]) == 1 and r["reasons"][0].startswith(expected), r["reasons"]


def test_encoder_noise_is_not_a_velocity_spike(tmp_path, leap):
    """Encoder noise inflates single-sample velocities by ~2 rad/s (with servo overshoot, past 5 rad/s); over 30 ms it does not."""
    r = qa_episode(good_episode(tmp_path, leap, encoder_noise=True))
    assert r["accepted"], r["reasons"]
    assert 2.5 < r["metrics"]["max_joint_velocity"] < 4.0
    with h5py.File(r["path"]) as f:
        raw_q, raw_t = f["extras/raw/joint_position"][()], f["extras/raw/joint_t"][()]
    assert windowed_velocity(raw_q, raw_t, 0.0)[0].max() > r["metrics"]["max_joint_velocity"] + 1.5   # the noise


def test_windowed_velocity_uneven_clock():
    t = np.cumsum(np.tile([0.008, 0.012], 50))                 # the twin's 100 Hz stream on 4 ms physics steps
    q = np.stack([2.0 * t, -t], axis=1)
    vel, vt = windowed_velocity(q, t, 0.03)
    np.testing.assert_allclose(vel, np.tile([2.0, 1.0], (len(vel), 1)), rtol=1e-9)
    assert len(vt) == len(t) - 3 and vt[0] == t[3]


def test_too_few_contacts_and_required_fingers(tmp_path, leap):
    assert required_fingers(24) == 2 and required_fingers(14) == 3 and required_fingers(3) == 3
    assert grasp_fingers(14) == ("thumb", "index", "middle") and grasp_fingers(3) == ("index", "middle", "ring", "little")
    path = good_episode(tmp_path, leap)
    with h5py.File(path, "a") as f:
        fc = f["extras/finger_contact"][()]
        fc[:, 1:] = 0
        f["extras/finger_contact"][...] = fc
    r = qa_episode(path)
    assert any(x.startswith("only 1 finger contacts in the stable grasp phase (< 3)") for x in r["reasons"])


def _only_thumb(path, leap, grasp_type, palm):
    """Rewrite an episode: only the thumb touches in the stable phase; palm contact as given (None: unrecorded)."""
    with h5py.File(path, "a") as f:
        fc = f["extras/finger_contact"][()]
        stable = fc.any(axis=1)
        fc[:, [i for i, k in enumerate(leap.fingers) if k != "thumb"]] = 0
        f["extras/finger_contact"][...] = fc
        if palm is not None:
            f["extras/palm_contact"] = (stable & palm).astype(np.uint8)
        meta = json.loads(f["metadata"][()])
        meta["grasp_type"] = grasp_type
        del f["metadata"]
        f["metadata"] = json.dumps(meta)
    return path


def test_palm_counts_for_a_wrap_where_recorded(tmp_path, leap):
    """A small-diameter wrap that bears on the palm and the thumb (the stand-in's marker) is a stable grasp."""
    from dexfactory.real.qa import palm_opposition

    assert palm_opposition(2) and palm_opposition(3) and not palm_opposition(6) and not palm_opposition(14)
    wrap = qa_episode(_only_thumb(good_episode(tmp_path / "a", leap), leap, 2, True))
    assert wrap["accepted"], wrap["reasons"]
    assert wrap["metrics"]["required_contacts"] == 2 and wrap["metrics"]["palm_counted"]
    no_palm = qa_episode(_only_thumb(good_episode(tmp_path / "b", leap), leap, 2, False))
    assert any(x.startswith("only 1 finger + palm contacts in the stable grasp phase (< 2)") for x in no_palm["reasons"])
    unrecorded = qa_episode(_only_thumb(good_episode(tmp_path / "c", leap), leap, 2, None))
    assert any(x.startswith("only 1 finger contacts in the stable grasp phase (< 3)") for x in unrecorded["reasons"])
    # the palm is no virtual finger of a pad grasp: prismatic 4 finger still needs 3 fingers
    pad = qa_episode(_only_thumb(good_episode(tmp_path / "d", leap), leap, 6, True))
    assert any(x.startswith("only 1 finger contacts in the stable grasp phase (< 3)") for x in pad["reasons"])


def test_stratified_success(tmp_path, leap):
    good_episode(tmp_path, leap, "ep-1", operator="op_a", success=True)
    good_episode(tmp_path, leap, "ep-2", operator="op_a", success=False)
    good_episode(tmp_path, leap, "ep-3", operator="op_b", success=True, residual_spike=True)
    report = qa_directory(tmp_path, QAThresholds())
    assert report["by_operator"]["op_a"]["success_rate"] == 0.5
    assert report["by_operator"]["op_b"]["success_rate"] == 1.0
    assert report["by_operator_object"]["op_a/mug"]["n"] == 2
    assert report["summary"]["accepted"] == 2 and report["summary"]["rejected"] == 1
    assert json.loads((tmp_path / "qa_report.json").read_text())["summary"]["episodes"] == 3


def test_a_grasp_held_exactly_the_minimum_passes(tmp_path, leap):
    """40 steps at 20 Hz are 2 s; float timestamps must not turn that into 1.99999 s < 2 s."""
    r = qa_episode(good_episode(tmp_path, leap, held_exactly_2s=True))
    assert r["accepted"], r["reasons"]
    assert r["metrics"]["grasp_held_s"] == pytest.approx(2.0)
