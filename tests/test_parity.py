"""The cpu and mjx engines run the same grasps to the same labels and near-equal trajectories.

Both MJX implementations run here: ``jax``, and ``warp`` (its kernels run on Warp's CPU
device when there is no GPU). MJX-JAX compiles for about a minute on a 2-core CPU, so the
tests keep two grasps and reuse one backend per impl (compiled phases are cached).
"""

import importlib.util

import numpy as np
import pytest

from dexfactory.scene.assemble import assemble
from dexfactory.sim import Loop, Phase, Schedule, State, make_backend
from dexfactory.validate import Grasps, disturbance_test

pytestmark = pytest.mark.mjx

# Stated tolerance over a 0.4 s closing phase (dt 4 ms): object position within 2 mm, hand joints
# within 0.05 rad. The engines differ in contact generation (MJX-JAX collides boxes as meshes by
# SAT), float32 vs float64, and solver warm starts; beyond that they should agree.
OBJECT_TOL = 0.002
JOINT_TOL = 0.05


@pytest.fixture(scope="module", params=["jax", "warp"])
def mjx_backend(request):
    if request.param == "warp" and importlib.util.find_spec("warp") is None:
        pytest.skip("warp-lang is not installed")
    return make_backend("mjx", impl=request.param)


@pytest.fixture(scope="module")
def two_grasps(example_groups):
    g = example_groups[("allegro", "tennis_ball")].grasps.take([0])
    opened = Grasps(g.root_pos, g.root_quat, g.pregrasp_q, g.pregrasp_q, g.pregrasp_q)
    return Grasps(*(np.concatenate([getattr(g, k), getattr(opened, k)]) for k in ("root_pos", "root_quat", "pregrasp_q", "grasp_q", "squeeze_q", "object_scale")))


def test_trajectories_match_on_a_short_run(allegro, tennis_ball, two_grasps, mjx_backend):
    scene = assemble(allegro, tennis_ball)
    g = two_grasps
    state = State.initial(scene.model, scene.initial_qpos(g.pregrasp_q, root_pos=g.root_pos, root_quat=g.root_quat), ctrl=g.pregrasp_q, mocap_pos=g.root_pos[:, None], mocap_quat=g.root_quat[:, None])
    sched = Schedule((Phase("grasp", 100, ctrl=g.grasp_q, record_every=10),))
    cpu = make_backend("cpu").run(scene, sched, state)
    mjx = mjx_backend.run(scene, sched, state)
    a = scene.object_qpos_adr
    obj_err = np.abs(cpu.records["qpos"][..., a : a + 3] - mjx.records["qpos"][..., a : a + 3]).max()
    joint_err = np.abs(cpu.records["qpos"][..., scene.hand_qpos_adr] - mjx.records["qpos"][..., scene.hand_qpos_adr]).max()
    assert obj_err < OBJECT_TOL, obj_err
    assert joint_err < JOINT_TOL, joint_err


def test_a_loop_matches_the_cpu_engine(allegro, tennis_ball, mjx_backend):
    """A feedback Loop (its rule traced with jax.numpy, on the device) runs as on the cpu engine."""
    from loop_rule import loop_case

    if mjx_backend.impl == "jax":
        pytest.skip("one Loop code path for both impls; checked on impl='warp' (MJX-JAX compiles for minutes)")
    scene = assemble(allegro, tennis_ball)
    rule, state, inputs, carry = loop_case(scene)
    sched = Schedule((Phase("settle", 1), Loop("pull", 4, 25, rule, inputs=inputs, carry=carry)))
    cpu = make_backend("cpu").run(scene, sched, state)
    mjx = mjx_backend.run(scene, sched, state)
    a = scene.object_qpos_adr
    assert np.abs(cpu.final.qpos[:, a : a + 3] - mjx.final.qpos[:, a : a + 3]).max() < OBJECT_TOL
    assert np.abs(cpu.final.qpos[:, scene.hand_qpos_adr] - mjx.final.qpos[:, scene.hand_qpos_adr]).max() < JOINT_TOL
    assert mjx.carry["blocks"].tolist() == [4, 4]
    assert np.allclose(mjx.carry["root"], cpu.carry["root"], atol=1e-6)
    assert np.allclose(mjx.final.mocap_pos, cpu.final.mocap_pos, atol=1e-6)


def test_success_labels_agree(allegro, tennis_ball, two_grasps, mjx_backend):
    cpu = disturbance_test(allegro, tennis_ball, two_grasps, engine="cpu", replicas=0)
    mjx = disturbance_test(allegro, tennis_ball, two_grasps, engine=mjx_backend, replicas=0)
    assert list(cpu.success) == [True, False]
    assert np.array_equal(cpu.success, mjx.success)
    assert np.abs(cpu.disp[0] - mjx.disp[0]).max() < 0.01


def test_randomised_worlds_agree(allegro, tennis_ball, two_grasps, mjx_backend):
    """Per-world physics (friction, mass, gains, damping) reach every world on both engines.

    MJX-Warp only: both impls share the per-world field path, and MJX-JAX would compile two
    more batch sizes, for minutes on a 2-core CPU.
    """
    if mjx_backend.impl == "jax":
        pytest.skip("per-world fields share one code path; checked on impl='warp'")
    kw = dict(replicas=2, randomization="default", seed=3)
    cpu = disturbance_test(allegro, tennis_ball, two_grasps, engine="cpu", **kw)
    mjx = disturbance_test(allegro, tennis_ball, two_grasps, engine=mjx_backend, **kw)
    assert np.array_equal(cpu.replica_success, mjx.replica_success)
    assert np.array_equal(cpu.success, mjx.success)


def test_several_checks_per_call_give_the_same_labels(allegro, tennis_ball, two_grasps):
    """The pushes' checks inside one device program (MJX-Warp, 5 a call, stopped worlds idle
    until the batch compacts) label as the cpu engine's one check a call."""
    if importlib.util.find_spec("warp") is None:
        pytest.skip("warp-lang is not installed")
    kw = dict(replicas=2, randomization="default", seed=3)
    cpu = disturbance_test(allegro, tennis_ball, two_grasps, engine="cpu", **kw)
    five = make_backend("mjx", impl="warp", checks_per_call=5)
    mjx = disturbance_test(allegro, tennis_ball, two_grasps, engine=five, **kw)
    assert np.array_equal(cpu.replica_success, mjx.replica_success)
    assert np.array_equal(cpu.success, mjx.success)
    assert np.abs(cpu.disp[0] - mjx.disp[0]).max() < 0.01
    assert mjx.steps < 6 * 3 * len(two_grasps) * 500 + 3 * len(two_grasps) * 200  # early stop ran


def test_scales_of_a_mesh_object_share_one_compile(allegro):
    """MJX-Warp: a mesh object's scales differ only in arrays passed as leaves, so the second
    scale reuses the first one's compiled phase, and the rollouts are those of MJX's own
    (static-mesh) model to the bit."""
    if importlib.util.find_spec("warp") is None:
        pytest.skip("warp-lang is not installed")
    from mujoco import mjx

    from dexfactory.scene.objects import get_object
    from dexfactory.sim.mjx import _phase_fn

    backend = make_backend("mjx", impl="warp")
    compiled = _phase_fn("warp", 1, ("qpos",), ())
    sched = Schedule((Phase("settle", 20),))
    scenes = [assemble(allegro, get_object("mug"), scale=scale) for scale in (0.9, 1.1)]
    states = [State.initial(s.model, np.tile(s.model.qpos0, (2, 1)), ctrl=np.zeros((2, s.model.nu))) for s in scenes]
    sizes, leaf_runs = [], []
    for scene, state in zip(scenes, states):
        leaf_runs.append(backend.run(scene, sched, state).records["qpos"])
        sizes.append(compiled._cache_size())
    static_runs = []
    for scene, state in zip(scenes, states):
        static = make_backend("mjx", impl="warp")
        static._models[id(scene.model)] = (scene.model, mjx.put_model(scene.model, impl="warp"))
        static_runs.append(static.run(scene, sched, state).records["qpos"])
    assert sizes[1] == sizes[0]
    assert not np.array_equal(leaf_runs[0], leaf_runs[1])  # the scales really differ
    for leaf, static in zip(leaf_runs, static_runs):
        assert np.array_equal(leaf, static)


def test_worlds_that_overflow_tight_buffers_run_again_roomy(allegro, tennis_ball, two_grasps):
    """MJX-Warp sizes constraint rows for a few contacts a world; a world that needs more
    overflows (MJX-Warp drops its constraints) and is run again with roomy buffers, so its
    rollout is the default-sized one. The open hand touches nothing and is not run again."""
    if importlib.util.find_spec("warp") is None:
        pytest.skip("warp-lang is not installed")
    from dexfactory.sim.mjx import MjxBackend

    scene = assemble(allegro, tennis_ball)
    g = two_grasps
    state = State.initial(scene.model, scene.initial_qpos(g.pregrasp_q, root_pos=g.root_pos, root_quat=g.root_quat),
                          ctrl=g.pregrasp_q, mocap_pos=g.root_pos[:, None], mocap_quat=g.root_quat[:, None])
    sched = Schedule((Phase("grasp", 100, ctrl=g.grasp_q, record_every=50),
                      Phase("squeeze", 100, ctrl=g.squeeze_q, record_every=50)))
    fixed_rows = 6 * scene.model.neq + int(scene.model.jnt_limited.sum())
    tight = MjxBackend(impl="warp", njmax=fixed_rows + 4)  # room for one contact (condim 4)
    sized = MjxBackend(impl="warp")
    a, b = tight.run(scene, sched, state), sized.run(scene, sched, state)
    assert a.info["rerun_roomy"] == 1  # the closing grasp, not the open hand
    assert "rerun_roomy" not in b.info
    assert np.allclose(a.records["qpos"], b.records["qpos"], atol=1e-5)
    assert not a.diverged.any()



def test_a_scene_set_batch_runs_each_members_physics(allegro, example_groups):
    """MJX-Warp: grasps on several objects in one call, two of them in one batch over a scene set
    (sizes and masses as per-world fields), end where each object's own scene takes them."""
    if importlib.util.find_spec("warp") is None:
        pytest.skip("warp-lang is not installed")
    from dexfactory.protocol import ValidationProtocol
    from dexfactory.scene.layout import PER_WORLD_FIELDS, assemble_sets
    from dexfactory.scene.objects import get_object
    from dexfactory.validate.disturbance import disturbance_test_many

    g = example_groups[("allegro", "tennis_ball")].grasps.take([0])
    backend = make_backend("mjx", impl="warp")
    # Two primitive members share a set (sizes, masses per world); two mesh objects of one
    # layout do not on MJX-Warp (mesh ids are no per-world field there): sets of their own.
    items = [(get_object(o), g) for o in ("tennis_ball", "baseball", "soda_can", "soup_can")]
    sets = assemble_sets(allegro, [(obj, 1.0) for obj, _ in items], physics=ValidationProtocol().effective_physics(),
                         per_world=PER_WORLD_FIELDS - backend.fixed_model_fields)
    assert sorted(len(s.members) for s in sets) == [1, 1, 2]
    alone = [disturbance_test(allegro, obj, g, engine=backend, replicas=0) for obj, g in items]
    together = disturbance_test_many(allegro, items, engine=backend, replicas=0, seeds=[0] * len(items), scene_sets=sets)
    for a, t in zip(alone, together):
        assert np.array_equal(a.success, t.success)
        assert np.abs(a.disp - t.disp).max() < 1e-6, np.abs(a.disp - t.disp).max()


def test_an_engine_call_compiles_only_its_own_programs(allegro, tennis_ball, two_grasps):
    """MJX-Warp at a new batch size compiles its phase, loop and field programs and nothing
    else: host arrays reach the device without one-op programs (an eager ``jnp.asarray`` or
    ``reshape`` compiles one per shape and dtype, which was most of a GPU job's compiles), and
    the same call again compiles nothing."""
    if importlib.util.find_spec("warp") is None:
        pytest.skip("warp-lang is not installed")
    import jax

    from dexfactory.randomize import nominal
    from dexfactory.validate.disturbance import PushChecks
    from dexfactory.protocol import ValidationProtocol

    compiled = []

    def record(event, duration, fun_name=None, **_):
        if event == "/jax/core/compile/backend_compile_duration":
            compiled.append(str(fun_name))

    jax.monitoring.register_event_duration_secs_listener(record)
    scene = assemble(allegro, tennis_ball, physics=ValidationProtocol().effective_physics())
    backend = make_backend("mjx", impl="warp", min_bucket=1)
    w = 3  # a batch size no other test runs
    g = two_grasps.take([0, 1, 0])
    state = State.initial(scene.model, scene.initial_qpos(g.pregrasp_q, root_pos=g.root_pos, root_quat=g.root_quat),
                          ctrl=g.pregrasp_q, mocap_pos=g.root_pos[:, None, :], mocap_quat=g.root_quat[:, None, :])
    rule = PushChecks.of(scene, ValidationProtocol())
    push = Loop("push", 2, 5, rule, inputs={"force": np.tile([[0.0, 0.0, 1.0]], (w, 1)), "first": np.zeros(w, int)},
                carry=rule.start(state))
    sched = Schedule((Phase("grasp", 10, ctrl=g.grasp_q), Phase("push", 10, object_force=np.tile([[1.0, 0.0, 0.0]], (w, 1)))))
    runs = []
    try:
        for _ in range(2):
            backend.run(scene, sched, state, nominal(w))
            backend.run(scene, Schedule((push,)), state, nominal(w))
            runs.append(list(compiled))
            compiled.clear()
    finally:
        jax.monitoring.unregister_event_duration_listener(record)
    assert "jit(run)" in runs[0]  # a new batch size: the phase and loop programs compiled
    assert set(runs[0]) <= {"jit(run)", "jit(_gather_worlds)", "jit(blank)", "jit(_object_xfrc)"}, runs[0]
    assert runs[1] == []  # the same calls again: every program cached
