"""JAX forward kinematics against mj_kinematics, and the DexPilot-style retargeter."""

from __future__ import annotations

import time

import jax
import mujoco
import numpy as np
import pytest

from dexfactory.errors import ConfigError
from dexfactory.real.kinematics import JaxKinematics
from dexfactory.real.retarget import RetargetConfig, Retargeter, umeyama
from dexfactory.real.teleop import OPEN_POSE, GRASP_POSTURES, TIP_INDEX, ScriptedOperator, blend


@pytest.mark.parametrize("hand_name", ["leap", "allegro"])
def test_fk_matches_mujoco(hand_name, request):
    hand = request.getfixturevalue(hand_name)
    model = hand.model()
    data = mujoco.MjData(model)
    kin = JaxKinematics(model, hand.joint_names)
    sites = kin.site_ids(hand.tip_sites)
    fk = jax.jit(lambda q: kin.forward(q))
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = rng.uniform(hand.lower, hand.upper)
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        xpos, xmat = fk(q)
        np.testing.assert_allclose(np.asarray(xpos), data.xpos, atol=1e-5)
        np.testing.assert_allclose(np.asarray(xmat).reshape(-1, 9), data.xmat, atol=1e-5)
        np.testing.assert_allclose(np.asarray(kin.sites(q, sites)), data.site_xpos[sites], atol=1e-5)


def test_fk_on_a_chain_with_offsets_and_a_slide():
    spec = mujoco.MjSpec()
    b = spec.worldbody.add_body(pos=[0.1, 0, 0], quat=[0.92, 0.38, 0, 0])
    b.add_joint(type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 1, 1], pos=[0.02, 0, 0], name="a", ref=0.3)
    b.add_geom(size=[0.01, 0, 0])
    c = b.add_body(pos=[0, 0.05, 0.01])
    c.add_joint(type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0], name="s")
    c.add_geom(size=[0.01, 0, 0])
    c.add_site(name="tip", pos=[0.03, 0, 0])
    m = spec.compile()
    d = mujoco.MjData(m)
    kin = JaxKinematics(m, ["a", "s"])
    q = np.array([0.7, 0.02])
    d.qpos[:] = q
    mujoco.mj_kinematics(m, d)
    np.testing.assert_allclose(np.asarray(kin.sites(q, kin.site_ids(["tip"]))), d.site_xpos, atol=1e-6)


def test_umeyama_recovers_a_similarity():
    rng = np.random.default_rng(1)
    src = rng.normal(size=(8, 3))
    angle = 0.4
    rot = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    dst = 1.4 * src @ rot.T + np.array([0.1, -0.2, 0.3])
    cal = umeyama(src, dst)
    assert np.isclose(cal.scale, 1.4) and np.allclose(cal.rotation, rot)


@pytest.fixture(scope="module")
def leap_retargeter():
    from dexfactory.scene.hands import load_hand

    r = Retargeter(load_hand("leap"))
    op = ScriptedOperator(noise_mm=1.0, skill=0.9, seed=0)
    r.calibrate(op.open_keypoints())
    return r, op


def test_open_hand_maps_to_the_open_pose(leap_retargeter):
    r, op = leap_retargeter
    r.reset()
    q, residual, _ = r.step(op.open_keypoints())
    assert residual < 0.5
    np.testing.assert_allclose(q, r.q_open, atol=0.02)


def test_scripted_stream_residual_speed_and_limits(leap_retargeter):
    r, op = leap_retargeter
    frames, _ = op.episode("tripod", np.zeros(3), rate_hz=20.0)
    r.reset()
    r.step(frames[0].keypoints)
    res, t0 = [], time.perf_counter()
    qs = []
    for f in frames:
        q, e, q_raw = r.step(f.keypoints)
        res.append(e)
        qs.append(q_raw)
    fps = len(frames) / (time.perf_counter() - t0)
    assert fps > 40.0, f"retargeting at {fps:.0f} frames/s; needs well above 20 Hz"
    assert np.mean(res) < 3.0 and np.percentile(res, 95) < 5.0
    qs = np.asarray(qs)
    hand = r.hand
    assert np.all(qs >= hand.safe_lower - 1e-5) and np.all(qs <= hand.safe_upper + 1e-5)


def test_ema_smoothing_alpha(leap_retargeter):
    r, op = leap_retargeter
    closed = op.model.keypoints(GRASP_POSTURES["medium_wrap"])
    r.reset()
    q1, _, raw1 = r.step(closed)
    np.testing.assert_allclose(q1, 0.7 * raw1 + 0.3 * r.q_open, atol=1e-6)


def test_fingertips_keep_the_collision_margin(leap_retargeter):
    r, op = leap_retargeter
    kp = op.model.keypoints(blend(OPEN_POSE, GRASP_POSTURES["tip_pinch"], 1.0)).copy()
    kp[9] = kp[4]                                   # human thumb tip on the index tip: robot must stay 4 mm apart
    r.reset()
    for _ in range(6):
        _, _, q = r.step(kp)
    tips, _ = r.robot_points(q)
    th, ix = r.fingers.index("thumb"), r.fingers.index("index")
    assert np.linalg.norm(tips[th] - tips[ix]) * 1e3 > 3.0


def test_config_validation():
    with pytest.raises(ConfigError):
        RetargetConfig(collision_margin_mm=10.0)
    with pytest.raises(ConfigError):
        RetargetConfig(ema_alpha=0.0)


def test_solver_reaches_the_constrained_optimum_at_joint_limits(allegro):
    """A closed tripod on the Allegro is out of reach: the solve ends with joints on their limits,
    and there no small move of any joint (inside the limits) brings the fingertips closer."""
    from dexfactory.real.teleop import HumanPose, grasp_posture

    r, op = Retargeter(allegro), ScriptedOperator("t")
    r.calibrate(op.open_keypoints())
    c = grasp_posture("tripod")
    closed = op.model.keypoints(HumanPose(c.flex * 1.2, c.abduct, c.opposition))
    r.reset()
    for s in np.linspace(0.0, 1.0, 12):
        r.step(op.model.keypoints(blend(OPEN_POSE, HumanPose(c.flex * 1.2, c.abduct, c.opposition), s)))
    for _ in range(5):
        _, residual, q = r.step(closed)
    target = np.asarray(r.targets(closed))
    assert residual > 5.0                                    # unreachable: the residual flags it
    assert ((q <= allegro.safe_lower + 1e-4) | (q >= allegro.safe_upper - 1e-4)).any()
    moves = [q]
    for j in range(allegro.dof):
        for d in (-0.05, 0.05):
            qq = q.copy()
            qq[j] = np.clip(qq[j] + d, allegro.safe_lower[j], allegro.safe_upper[j])
            moves.append(qq)
    tips = jax.jit(jax.vmap(lambda qq: r.kin.sites(qq, r._tips)))(np.asarray(moves, np.float32))
    err = np.linalg.norm(np.asarray(tips) - target, axis=-1).mean(axis=1) * 1e3
    assert np.all(err[1:] > err[0] - 0.3), (np.argmin(err), err.min(), err[0])


@pytest.fixture(scope="module")
def allegro_calibrated(allegro):
    r = Retargeter(allegro)
    op = ScriptedOperator("cal", squeeze=1.2, noise_mm=1.0, skill=0.9, seed=3)
    r.calibrate(op.open_keypoints(), op.calibration_keypoints())
    return r, op


def test_allegro_follows_the_operators_precision_grasps(allegro_calibrated):
    """Calibrated with a fist and pinches, the Allegro follows the scripted operator's precision
    grasps (and the lateral pinch) within the QA's 5 mm at every step; with the open-hand-only
    mapping (motion scaled by finger length) the same closed pinches ask for tips out of its reach."""
    r, op = allegro_calibrated
    for grasp in ("tip_pinch", "tripod", "palmar_pinch", "lateral"):
        frames, _ = op.episode(grasp, np.zeros(3), rate_hz=20.0)
        r.reset()
        res = np.array([r.step(f.keypoints)[1] for f in frames])
        assert res.max() < 5.0 and np.percentile(res, 95) < 4.0, (grasp, res.max(), np.percentile(res, 95))
    try:
        r.calibrate(op.open_keypoints())
        for grasp in ("tip_pinch", "tripod"):
            frames, _ = op.episode(grasp, np.zeros(3), rate_hz=20.0)
            r.reset()
            assert max(r.step(f.keypoints)[1] for f in frames) > 5.0, grasp          # what the calibration fixes
    finally:
        r.calibrate(op.open_keypoints(), op.calibration_keypoints())


def test_calibration_keeps_the_open_hand_and_lands_pinches_on_the_robot(allegro_calibrated):
    r, op = allegro_calibrated
    np.testing.assert_allclose(r.targets(op.open_keypoints()), r.robot_points(r.q_open)[0], atol=1e-6)
    pinch = op.calibration_keypoints()["pinch_index"]
    q = r.robot_pose_for(*pinch)
    tips, _ = r.robot_points(q)
    th, ix = r.fingers.index("thumb"), r.fingers.index("index")
    human_v = pinch[0][TIP_INDEX["index"]] - pinch[0][TIP_INDEX["thumb"]]
    np.testing.assert_allclose(tips[ix] - tips[th], r.calibration.scale * r.calibration.rotation @ human_v, atol=2e-3)
    assert np.all(q >= r.hand.safe_lower - 1e-5) and np.all(q <= r.hand.safe_upper + 1e-5)
    assert np.linalg.norm(r.targets(pinch[0]) - tips, axis=1).mean() < 3e-3
