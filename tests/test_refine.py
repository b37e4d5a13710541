"""Stage 2 on the real cpu engine: springs close a pinch, filters reject, squeeze presses, pregrasp clears."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from dexfactory.scene.assemble import assemble
from dexfactory.scene.hands import load_hand
from dexfactory.scene.objects import load_object_set
from dexfactory.sim import make_backend
from dexfactory.synth.config import RefineConfig
from dexfactory.synth.refine import (ACCEPTED, JOINT_LIMITS, MISSING_CONTACT, PENETRATION, RefineInputs, _clear_approach, _collider_distances,
                                     place_hand, group_bits, measure, refine, scene_info)


@pytest.fixture(scope="module")
def pinch():
    """An egg held between the index and thumb pads of a half-closed Allegro (a tip pinch).

    The egg is centred between the two fingertip sites, which are ~5.6 cm apart while the egg
    is ~4.3 cm wide, so the springs must close both fingers by a few millimetres.
    """
    hand = load_hand("allegro")
    egg = next(o for o in load_object_set("household") if o.id == "egg")
    scene = assemble(hand, egg, scale=1.0, object_joint="fixed")
    m, d = scene.model, mujoco.MjData(scene.model)
    q = (hand.lower + hand.upper) / 2
    q[12] = 1.2
    d.qpos[scene.hand_qpos_adr] = q
    mujoco.mj_kinematics(m, d)
    sites = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, s) for s in ("index_tip", "thumb_tip")]
    bodies = [int(m.site_bodyid[s]) for s in sites]
    local = [d.xmat[b].reshape(3, 3).T @ (d.site_xpos[s] - d.xpos[b]) for s, b in zip(sites, bodies)]
    centre = d.site_xpos[sites].mean(axis=0)
    return dict(hand=hand, egg=egg, scene=scene, q=q, bodies=bodies, local=np.array(local), centre=centre)


def _inputs(p, offsets, required=("index", "thumb")):
    n = len(offsets)
    info = scene_info(p["scene"])
    return RefineInputs(
        root_pos=-p["centre"][None] + np.asarray(offsets, dtype=float),
        root_quat=np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
        q=np.tile(p["q"], (n, 1)),
        contact_body=np.tile(p["bodies"], (n, 1)),
        contact_local=np.tile(p["local"], (n, 1, 1)),
        required_bits=np.full(n, group_bits(info, required)),
    )


@pytest.fixture(scope="module")
def refined(pinch):
    inputs = _inputs(pinch, [[0, 0, 0], [0, 0, 0.004], [0.004, 0, 0]])
    return inputs, refine(pinch["scene"], make_backend("cpu"), inputs, RefineConfig())


def test_springs_close_the_pinch_onto_the_object(pinch, refined):
    inputs, res = refined
    scene = pinch["scene"]
    info = scene_info(scene)
    d = mujoco.MjData(scene.model)
    assert (res.reason == ACCEPTED).all(), res.reason
    for i in range(len(inputs)):
        place_hand(scene, d, inputs.root_pos[i], inputs.root_quat[i], inputs.q[i])
        before, _, _ = _collider_distances(scene, d, info, 0.05)
        place_hand(scene, d, inputs.root_pos[i], inputs.root_quat[i], res.grasp_q[i])
        after, _, _ = _collider_distances(scene, d, info, 0.05)
        for group in ("index", "thumb"):
            on_group = info.collider_group == info.group_names.index(group)
            assert after[on_group].min() <= 0.002  # the refined one does, within 2 mm
        assert after.min() >= -0.001  # and does not penetrate
        assert before.min() < -0.005 or before.min() > 0.003  # the template pose was off the surface
        assert np.abs(res.grasp_q[i] - inputs.q[i]).max() > 0.01  # the fingers moved
    assert (res.max_penetration <= 1e-3).all()
    assert (res.qp_residual <= 1e-3).all()
    bits = group_bits(info, ["index", "thumb"])
    assert ((res.finger_contacts & bits) == bits).all()
    assert (res.n_contacts >= 2).all()
    assert res.physics_steps > 0


def test_rejects_missing_group_and_penetration(pinch):
    # Requiring the ring finger (which the springs never pull) -> missing contact; pushing the
    # palm 2 cm into the egg -> penetration the fingers cannot undo.
    missing = _inputs(pinch, [[0, 0, 0]], required=("index", "thumb", "ring"))
    res = refine(pinch["scene"], make_backend("cpu"), missing, RefineConfig())
    assert res.reason.tolist() == [MISSING_CONTACT]
    scene = pinch["scene"]
    palm_face = np.asarray(pinch["hand"].config.palm_frame.pos)
    deep = _inputs(pinch, [[0.0, 0.0, 0.0]])
    deep.root_pos[:] = -(palm_face + [0.0, 0.0, 0.012])  # egg centre 1.2 cm off the palm face: ~1 cm deep
    res = refine(scene, make_backend("cpu"), deep, RefineConfig(move_root=False))
    assert res.reason.tolist() == [PENETRATION]
    assert res.max_penetration[0] > 1e-3
    # With the root's loose weld on, the palm backs out along the object normal instead.
    loose = refine(scene, make_backend("cpu"), deep, RefineConfig())
    assert loose.max_penetration[0] < res.max_penetration[0] - 5e-3
    assert loose.root_pos[0, 2] < deep.root_pos[0, 2] - 5e-3  # palm +z faces the egg: the root moved back


def test_squeeze_presses_and_pregrasp_clears(pinch, refined):
    inputs, res = refined
    scene = pinch["scene"]
    m = scene.model
    info = scene_info(scene)
    d = mujoco.MjData(m)
    for i in range(len(inputs)):
        # Hold the pose with ctrl = grasp_q, then with ctrl = squeeze_q: the squeeze must press.
        forces = []
        for ctrl in (res.grasp_q[i], res.squeeze_q[i]):
            mujoco.mj_resetData(m, d)
            place_hand(scene, d, res.root_pos[i], res.root_quat[i], res.grasp_q[i])
            d.ctrl[scene.actuator_ids] = ctrl
            for _ in range(100):
                mujoco.mj_step(m, d)
            f6 = np.zeros(6)
            total = 0.0
            for c in range(d.ncon):
                mujoco.mj_contactForce(m, d, c, f6)
                total += f6[0]
            forces.append(total)
        assert forces[1] > forces[0] + 0.5, forces
        place_hand(scene, d, inputs.root_pos[i], inputs.root_quat[i], res.pregrasp_q[i])
        dist, _, _ = _collider_distances(scene, d, info, 0.05, which=info.tip_collider)
        at_limit = np.isclose(res.pregrasp_q[i], info.safe_lower) | np.isclose(res.pregrasp_q[i], info.safe_upper)
        assert dist[info.tip_collider].min() >= 0.04 - 1e-6 or at_limit.any()
        assert res.pregrasp_clearance[i] == pytest.approx(dist[info.tip_collider].min(), abs=1e-6)
        # Never less clear than the grasp itself (a linearised opening step can overshoot into the object).
        place_hand(scene, d, inputs.root_pos[i], inputs.root_quat[i], res.grasp_q[i])
        at_grasp, _, _ = _collider_distances(scene, d, info, 0.05, which=info.tip_collider)
        assert res.pregrasp_clearance[i] >= at_grasp[info.tip_collider].min() - 1e-9
        assert np.all(res.pregrasp_q[i] >= info.lower - 1e-9) and np.all(res.pregrasp_q[i] <= info.upper + 1e-9)


def test_stored_targets_stay_in_the_range_a_station_commands(pinch, refined):
    # A real station clamps targets to the safe range (the hand's margin inside the stops); a
    # squeeze stored past it would lose its press there (the pinch gaps of the mixing layer).
    inputs, res = refined
    hand = pinch["hand"]
    for q in (res.grasp_q, res.squeeze_q, res.pregrasp_q):
        assert np.all(q >= hand.safe_lower - 1e-12) and np.all(q <= hand.safe_upper + 1e-12)
    # A pose in the margin is measured at the clamped pose; one past the stops is rejected.
    j = 12  # the thumb joint the fixture bends
    q = np.tile(res.grasp_q[0], (2, 1))  # the refined pinch of the first candidate, which is at offset 0
    q[0, j] = 0.5 * (hand.safe_upper[j] + hand.upper[j])
    q[1, j] = hand.upper[j] + np.radians(2.0)
    two = _inputs(pinch, [[0, 0, 0], [0, 0, 0]])
    out = measure(pinch["scene"], two, q, np.zeros(2, bool), RefineConfig())
    assert out.grasp_q[0, j] == pytest.approx(hand.safe_upper[j])
    assert out.reason[1] == JOINT_LIMITS
    assert np.all(out.squeeze_q <= hand.safe_upper + 1e-12)


def test_stage_2_is_one_engine_call_with_targets_and_two_without(pinch):
    """The spring updates run as one Loop inside the engine, not one engine call per update."""
    from dataclasses import replace

    calls = []

    class Counting:
        def __init__(self, inner):
            self.inner = inner

        def run(self, scene, schedule, state, params=None, record=("qpos",)):
            calls.append([type(p).__name__ for p in schedule.phases])
            return self.inner.run(scene, schedule, state, params, record)

    inputs = _inputs(pinch, [[0, 0, 0]])
    refine(pinch["scene"], Counting(make_backend("cpu")), inputs, RefineConfig())
    assert calls == [["Phase"], ["Loop"]]  # no stage-1 targets: contacts projected after the settle
    calls.clear()
    given = replace(inputs, targets=np.zeros((1, 2, 3)), target_normals=np.tile([0.0, 0.0, 1.0], (1, 2, 1)))
    out = refine(pinch["scene"], Counting(make_backend("cpu")), given, RefineConfig())
    assert calls == [["Loop"]]  # stage 1's targets: all 21 blocks in one call
    assert out.physics_steps == 21 * 10


def test_host_pool_gives_the_same_refinement(pinch, refined, monkeypatch):
    """Stage 2's geometry over two worker processes: the same verdicts, poses and metrics."""
    from dexfactory.synth import hostpool

    monkeypatch.setattr(hostpool, "MIN_ROWS", 1)  # split even three candidates over the workers
    inputs, expected = refined
    pool = hostpool.HostPool(2)
    try:
        got = refine(pinch["scene"], make_backend("cpu"), inputs, RefineConfig(), pool=pool)
        assert pool._executor is not None  # the rows really went to the workers
    finally:
        pool.close()
    for name, want in vars(expected).items():
        if isinstance(want, np.ndarray):
            np.testing.assert_array_equal(getattr(got, name), want, err_msg=name)


def _sigint_handler(scene, rows):
    import signal

    return np.full(len(rows), signal.getsignal(signal.SIGINT) == signal.SIG_IGN)


def test_host_pool_workers_leave_ctrl_c_to_the_job(pinch, monkeypatch):
    """Ctrl-C reaches the whole process group; the workers ignore it, so the job stops in the
    parent (which closes the pool) rather than in sixteen worker tracebacks."""
    from dexfactory.synth import hostpool

    monkeypatch.setattr(hostpool, "MIN_ROWS", 1)
    pool = hostpool.HostPool(2)
    try:
        ignored = pool.map_rows(_sigint_handler, pinch["scene"], (np.arange(4),))
        assert pool._executor is not None
    finally:
        pool.close()
    assert ignored.all()


def _approach_setup(pinch):
    """The pinch scene with what the approach tests share: scene info, MjData, the default
    refine config, the hand and its index finger's joint columns."""
    scene = pinch["scene"]
    hand = scene.hand
    index = [hand.joint_names.index(j) for j in hand.config.fingers["index"].joints]
    return scene, scene_info(scene), mujoco.MjData(scene.model), RefineConfig(), hand, index


def test_approach_path_from_the_pregrasp_stays_out_of_the_object(pinch, refined):
    """The test closes the hand on the straight joint path pregrasp -> grasp: no finger collider
    may be ``approach_cut_depth`` deeper in the object on it than at the grasp. A pregrasp with the index curled
    *into* the object (its path starts inside) has that finger's opening cut back."""
    inputs, res = refined
    scene, info, d, cfg, hand, index = _approach_setup(pinch)
    finger_cols = info.finger_collider

    def deepest_cut(i, pre):
        place_hand(scene, d, res.root_pos[i], res.root_quat[i], res.grasp_q[i])
        at_grasp, _, _ = _collider_distances(scene, d, info, 0.01, which=finger_cols)
        worst = -np.inf
        for a in np.arange(cfg.approach_checks) / cfg.approach_checks:
            place_hand(scene, d, res.root_pos[i], res.root_quat[i], pre + a * (res.grasp_q[i] - pre))
            dist, _, _ = _collider_distances(scene, d, info, 0.01, which=finger_cols)
            worst = max(worst, float(np.max((np.minimum(at_grasp, 0.0) - dist)[finger_cols])))
        return worst  # > approach_cut_depth: the path cuts deeper than the grasp

    for i in range(len(inputs)):
        assert deepest_cut(i, res.pregrasp_q[i]) <= cfg.approach_cut_depth + 1e-9
        into = res.grasp_q[i].copy()
        into[index[1:]] = np.minimum(into[index[1:]] + 0.6, info.upper[index[1:]])  # flex further
        assert deepest_cut(i, into) > cfg.approach_cut_depth
        q, _ = _clear_approach(scene, d, info, res.root_pos[i], res.root_quat[i], res.grasp_q[i], into, 0.0, cfg)
        assert deepest_cut(i, q) <= cfg.approach_cut_depth + 1e-9
        assert np.abs(q[index] - res.grasp_q[i][index]).max() < 0.5 * np.abs(into[index] - res.grasp_q[i][index]).max()
        others = np.setdiff1d(np.arange(hand.dof), index)
        np.testing.assert_allclose(q[others], into[others])  # the other fingers' paths were clear


def test_a_cut_back_finger_that_would_start_inside_the_object_backs_off_instead(pinch, refined):
    """A grasp whose index presses into the object (stage 2 tolerates 1 mm) and a pregrasp whose
    index path cuts through it: cut back towards the grasp, the index would start inside the free
    object and push it alone. It starts ``approach_backoff`` clear instead; the rest is as cut."""
    inputs, res = refined
    scene, info, d, cfg, hand, index = _approach_setup(pinch)
    index_cols = info.collider_group == info.group_names.index("index")
    others = np.setdiff1d(np.arange(hand.dof), index)

    def start_distances(i, q):
        place_hand(scene, d, res.root_pos[i], res.root_quat[i], q)
        return _collider_distances(scene, d, info, 0.01, which=index_cols)[0]

    checked = 0
    for i in range(len(inputs)):
        pressed = res.grasp_q[i].copy()
        for _ in range(40):  # flex the index until one of its colliders is inside the object
            if start_distances(i, pressed)[index_cols].min() < -2e-4:
                break
            pressed[index[1:]] = np.minimum(pressed[index[1:]] + 0.01, info.upper[index[1:]])
        else:
            continue
        into = pressed.copy()
        into[index[1:]] = np.minimum(into[index[1:]] + 0.6, info.upper[index[1:]])
        q, _ = _clear_approach(scene, d, info, res.root_pos[i], res.root_quat[i], pressed, into, 0.0, cfg)
        assert start_distances(i, q)[index_cols & info.tip_collider].min() >= 0.5 * cfg.approach_backoff
        np.testing.assert_allclose(q[others], into[others])
        off = cfg.model_copy(update={"approach_backoff": 0.0})
        q_off, _ = _clear_approach(scene, d, info, res.root_pos[i], res.root_quat[i], pressed, into, 0.0, off)
        assert start_distances(i, q_off)[index_cols].min() < 0  # without the back-off it starts inside
        checked += 1
    assert checked > 0



def test_a_qp_that_has_not_converged_is_solved_again_before_it_rejects():
    """The contact-force QP runs a fixed number of iterations: a contact set over the threshold
    after the first solve is solved again, longer, and only rejected if it stays over."""
    from dexfactory.synth.refine import qp_residuals

    rng = np.random.default_rng(0)  # three contacts on a pen-sized cylinder (r 7 mm), many sets
    ang, z = rng.uniform(0, 2 * np.pi, size=(256, 3)), rng.uniform(-0.03, 0.03, size=(256, 3))
    points = np.stack([0.007 * np.cos(ang), 0.007 * np.sin(ang), z], -1)
    inward = -np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], -1)
    mask = np.ones((256, 3), bool)
    once = qp_residuals(points, inward, mask, RefineConfig(qp_retry_iters=0))
    twice = qp_residuals(points, inward, mask, RefineConfig(qp_retry_iters=4000))
    limit = RefineConfig().max_qp_residual
    assert (twice <= once).all()
    np.testing.assert_array_equal(twice[once <= limit], once[once <= limit])  # only rejects are solved again
    rescued = (once > limit) & (twice <= limit)
    assert rescued.any() and (twice > limit).any()  # some converge, some sets truly cannot hold
