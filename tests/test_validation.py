"""The six-direction disturbance test and the lift test on real MuJoCo physics."""

import numpy as np
import pytest

from dexfactory.randomize import draw, load_preset
from dexfactory.scene.assemble import PhysicsOptions, assemble
from dexfactory.sim import make_backend
from dexfactory.validate import Grasps, ValidationProtocol, disturbance_test, lift_test
from dexfactory.validate.disturbance import run_disturbance


def _open_hand(g: Grasps) -> Grasps:
    return Grasps(g.root_pos, g.root_quat, g.pregrasp_q, g.pregrasp_q, g.pregrasp_q, g.object_scale)


@pytest.mark.parametrize("hand_name", ["allegro", "leap"])
def test_known_good_ball_grasp_passes_and_open_fingers_fail(hand_name, example_groups, tennis_ball, request):
    hand = request.getfixturevalue(hand_name)
    g = example_groups[(hand_name, "tennis_ball")].grasps.take([0])
    good = disturbance_test(hand, tennis_ball, g, replicas=0)
    assert good.success[0]
    assert good.disp.shape == (1, 6) and good.rot_deg.shape == (1, 6)
    assert good.disp.max() < 0.05 and good.rot_deg.max() < 15
    opened = disturbance_test(hand, tennis_ball, _open_hand(g), replicas=0)
    assert not opened.success[0]
    assert opened.disp.max() >= 0.05


def test_heavy_object_on_low_friction_fails(allegro, tennis_ball, example_groups):
    """2 kg under 0.1 friction: the push (10 m/s^2 x mass = 20 N) overcomes the grip."""
    g = example_groups[("allegro", "tennis_ball")].grasps.take([0])
    heavy = ValidationProtocol(physics=PhysicsOptions(friction=(0.1, 0.02, 0.0001), object_mass=2.0))
    r = disturbance_test(allegro, tennis_ball, g, replicas=0, protocol=heavy)
    assert not r.success[0]


def test_soft_success_over_randomised_replicas(allegro, tennis_ball, example_groups):
    g = example_groups[("allegro", "tennis_ball")].grasps.take([0, 1])
    r = disturbance_test(allegro, tennis_ball, g, replicas=3, randomization="default", seed=1)
    assert r.replica_success.shape == (2, 3)
    assert np.allclose(r.soft_success, r.replica_success.mean(axis=1))
    assert r.params["friction"].shape == (2, 3)
    assert (r.params["friction"] >= 0.3).all() and (r.params["friction"] <= 1.0).all()
    again = disturbance_test(allegro, tennis_ball, g, replicas=3, randomization="default", seed=1)
    assert np.array_equal(again.replica_success, r.replica_success)
    # With no randomisation there is nothing to replicate: soft success is the nominal label.
    plain = disturbance_test(allegro, tennis_ball, g, replicas=3, randomization=load_preset("none"))
    assert plain.replica_success.shape == (2, 0) and np.array_equal(plain.soft_success, plain.success.astype(float))


def test_early_stop_gives_the_same_labels(allegro, tennis_ball, example_groups):
    g = example_groups[("allegro", "tennis_ball")].grasps
    both = [disturbance_test(allegro, tennis_ball, g, replicas=0, protocol=ValidationProtocol(early_stop=e)) for e in (True, False)]
    assert np.array_equal(both[0].success, both[1].success)
    assert both[0].steps < both[1].steps  # the failed open-hand grasp stopped early


def test_a_failed_replica_stops_its_other_pushes_with_the_full_tests_labels(allegro, tennis_ball, example_groups):
    g = example_groups[("allegro", "tennis_ball")].grasps
    full, early = (disturbance_test(allegro, tennis_ball, g, replicas=3, randomization="default", seed=1,
                                    protocol=ValidationProtocol(early_stop=e)) for e in (False, True))
    assert full.replica_success.any() and not full.replica_success.all()
    assert np.array_equal(full.replica_success, early.replica_success)
    assert np.array_equal(full.success, early.success)
    # Nominal worlds keep every push (their per-direction maxima are stored).
    held = full.disp < 0.05
    np.testing.assert_allclose(early.disp[held], full.disp[held], atol=1e-3)
    # The sibling stop itself saves steps: the same worlds with and without it.
    scene = assemble(allegro, tennis_ball)
    worlds = g.take(np.repeat(np.arange(len(g)), 2))
    params = draw(load_preset("default"), len(worlds), np.random.default_rng(1))
    every = np.ones(len(worlds), dtype=bool)
    runs = [run_disturbance(scene, worlds, params, make_backend("cpu"), ValidationProtocol(), label_only=mask)
            for mask in (None, every)]
    failed = [((d >= 0.05) | (a >= 15.0)).any(axis=1) for d, a, _ in runs]
    assert failed[0].any() and np.array_equal(failed[0], failed[1])
    assert runs[1][2] < runs[0][2]


def test_settled_grasps_stop_early_with_the_full_tests_labels(allegro, tennis_ball, example_groups):
    g = example_groups[("allegro", "tennis_ball")].grasps
    full, settled = (disturbance_test(allegro, tennis_ball, g, replicas=0, protocol=ValidationProtocol(settle_stop=s))
                     for s in (False, True))
    assert full.success.any()  # held grasps are what settle stop cuts short
    assert np.array_equal(full.success, settled.success)
    assert settled.steps < full.steps
    # A held object barely moves after it settles: its maxima are the full test's, to creep.
    held = full.disp < 0.05
    np.testing.assert_allclose(settled.disp[held], full.disp[held], atol=1e-3)


@pytest.mark.parametrize("motion, stops", [
    ("rest", True),        # still for two checks in a row
    ("creep_fast", False),  # 1 mm/s: over the 0.3 mm/s limit
    ("speeding_up", False),  # under the limit but faster each check: a slip on its way
    ("finger_moving", False),
])
def test_settle_watch(allegro, tennis_ball, motion, stops):
    from dexfactory.scene.assemble import assemble
    from dexfactory.sim import State
    from dexfactory.validate.disturbance import PushChecks

    scene = assemble(allegro, tennis_ball)
    rule = PushChecks.of(scene, ValidationProtocol())
    a, v = scene.object_qpos_adr, scene.object_dof_adr
    state = State.initial(scene.model, scene.initial_qpos(np.zeros((1, scene.dof))), ctrl=np.zeros((1, scene.dof)))
    carry = rule.start(state)
    speeds = {"rest": [0.0, 0.0, 0.0], "creep_fast": [1e-3] * 3, "speeding_up": [1e-5, 1e-4, 2.5e-4],
              "finger_moving": [0.0, 0.0, 0.0]}[motion]
    qpos, qvel = state.qpos.copy(), state.qvel.copy()
    for check, speed in enumerate(speeds):
        qpos, qvel = qpos.copy(), qvel.copy()
        qpos[:, a] += speed * rule.interval
        qvel[:, v] = speed
        if motion == "finger_moving":
            qvel[:, scene.hand_dof_adr[0]] = 0.1
        carry = rule.check(np, check, qpos, qvel, carry)
    assert (not carry["live"][0]) == stops


def test_push_checks_agree_between_numpy_and_jax(allegro, tennis_ball):
    """The rule the mjx engine traces with jax.numpy computes what the cpu engine's numpy does."""
    import jax
    import jax.numpy as jnp

    from dexfactory.scene.assemble import assemble
    from dexfactory.sim import State
    from dexfactory.validate.disturbance import PushChecks

    scene = assemble(allegro, tennis_ball)
    rule = PushChecks.of(scene, ValidationProtocol())
    a = scene.object_qpos_adr
    rng = np.random.default_rng(0)
    w = 64
    state = State.initial(scene.model, scene.initial_qpos(np.zeros((w, scene.dof))), ctrl=np.zeros((w, scene.dof)))
    carry = rule.start(state)
    qpos, qvel = state.qpos.copy(), state.qvel.copy()
    for check in range(4):
        # Half the worlds creep (some past the limits), half stay still; one diverges.
        qpos[:, a : a + 3] += rng.normal(0.0, 0.02, (w, 3)) * (np.arange(w) % 2)[:, None]
        qpos[:, a + 3 : a + 7] = np.array([1.0, 0.0, 0.0, 0.0]) + rng.normal(0, 0.05, (w, 4)) * (np.arange(w) % 2)[:, None]
        qvel[:] = rng.normal(0.0, 1e-4, qvel.shape) * (np.arange(w) % 2)[:, None]
        qpos[3, 0] = np.nan if check == 2 else qpos[3, 0]
        ref = rule.check(np, check, qpos, qvel, carry)
        traced = jax.jit(lambda q, v, c, k: rule.check(jnp, k, q, v, c))(qpos, qvel, carry, check)
        for name in ref:
            np.testing.assert_allclose(np.asarray(traced[name], dtype=float), np.asarray(ref[name], dtype=float),
                                       rtol=1e-4, atol=1e-5, err_msg=name)
        carry = ref
    assert not carry["live"][3] and np.isinf(carry["max_disp"][3])
    still = np.arange(w) % 2 == 0
    assert not carry["live"][still].any() and (carry["max_disp"][still] < 0.05).all()  # settled, passed
    assert (carry["max_disp"][~still] >= 0.05).any() and (carry["max_disp"][~still] < 0.05).any()


def test_hard_variant_is_not_easier(allegro, tennis_ball, example_groups):
    g = example_groups[("allegro", "tennis_ball")].grasps
    normal = disturbance_test(allegro, tennis_ball, g, replicas=0)
    hard = disturbance_test(allegro, tennis_ball, g, replicas=0, protocol=ValidationProtocol(hard=True))
    assert (hard.disp.max(axis=1) >= normal.disp.max(axis=1) - 1e-3).all()


def test_lift_test_holds_a_cube_and_drops_it_with_open_fingers(allegro, example_groups):
    from dexfactory.scene.objects import get_object

    cube = get_object("cube_5cm")
    g = example_groups[("allegro", "cube_5cm")].grasps.take([0])
    held = lift_test(allegro, cube, g)
    assert held.success[0] and held.lift_height[0] > 0.08
    dropped = lift_test(allegro, cube, _open_hand(g))
    assert not dropped.success[0] and dropped.lift_height[0] < 0.02


def test_every_bundled_example_matches_its_label(allegro, leap, example_groups):
    from dexfactory.scene.objects import get_object

    hands = {"allegro": allegro, "leap": leap}
    for (hand, obj), group in example_groups.items():
        r = disturbance_test(hands[hand], get_object(obj), group.grasps, replicas=0)
        expected = np.array(group.expected_success)
        assert np.array_equal(r.success, expected), (hand, obj, r.disp.max(axis=1))


def test_lagged_compaction_gives_the_same_maxima(allegro, tennis_ball, example_groups):
    """Failed push worlds kept in the batch (as on MJX-Warp) change no label and no maximum."""
    from dexfactory.sim import make_backend

    g = example_groups[("allegro", "tennis_ball")].grasps
    g = g.take(np.concatenate([np.arange(len(g)), np.arange(len(g))]))
    lagged = make_backend("cpu")
    lagged.compact_below = 0.25
    out = [disturbance_test(allegro, tennis_ball, g, engine=e, replicas=0) for e in ("cpu", lagged)]
    assert not out[0].success.all()  # some worlds fail, so the two paths differ in what they run
    assert np.array_equal(out[0].success, out[1].success)
    np.testing.assert_allclose(out[0].disp, out[1].disp, atol=1e-9)
    np.testing.assert_allclose(out[0].rot_deg, out[1].rot_deg, atol=1e-9)
    assert out[1].steps > out[0].steps
