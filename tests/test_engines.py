"""Scene assembly and the cpu engine: schedules, per-world parameters, forking."""

import importlib.util

import mujoco
import numpy as np
import pytest

from dexfactory.randomize import nominal
from dexfactory.scene.assemble import assemble
from dexfactory.sim import Loop, Phase, Schedule, State, make_backend, world_fields
from dexfactory.sim.schedule import phase_xfrc

from loop_rule import loop_case


@pytest.fixture(scope="module")
def scene(allegro, tennis_ball):
    return assemble(allegro, tennis_ball)


def test_assembly_is_mocap_rooted_with_explicit_pairs(scene, allegro):
    m = scene.model
    assert m.nmocap == 1 and m.neq == 1  # the hand root is welded to its mocap body
    assert m.body_mocapid[scene.body_id("palm")] == -1 and m.body_mocapid[scene.body_id("hand_mocap")] == scene.mocap_id
    assert m.nu == allegro.dof == 16
    assert len(scene.hand_pairs) == len(scene.hand_collider_geoms) * len(scene.object_geoms)
    assert np.all(m.geom_contype == 0) and np.all(m.geom_conaffinity == 0)  # only the pairs collide
    assert m.opt.timestep == pytest.approx(0.004) and np.allclose(m.opt.gravity, 0)
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC and m.opt.impratio == pytest.approx(10)
    assert m.body_mass[scene.object_body] == pytest.approx(0.1)
    assert np.all(m.pair_dim[scene.hand_pairs] == 4)


def test_table_and_fixed_object(allegro, tennis_ball):
    s = assemble(allegro, tennis_ball, table=True, object_joint="fixed")
    assert s.object_qpos_adr == -1 and len(s.table_pairs) == len(s.object_geoms)


def test_position_control_ramp_reaches_target(scene, allegro):
    w = 3
    q0 = np.zeros((w, 16)).clip(allegro.safe_lower, allegro.safe_upper)
    target = q0 + np.linspace(0.1, 0.4, w)[:, None] * (allegro.safe_upper - q0)
    state = State.initial(scene.model, scene.initial_qpos(q0, root_pos=[0.0, 0.0, 0.3]), ctrl=q0, mocap_pos=np.array([[[0.0, 0.0, 0.3]]] * w))
    r = make_backend("cpu").run(scene, Schedule((Phase("close", 200, ctrl=target, record_every=50), Phase("hold", 150))), state)
    assert r.records["qpos"].shape == (w, 5, scene.model.nq)
    assert r.record_phase == ["close"] * 4 + ["hold"]
    err = np.abs(r.final.qpos[:, scene.hand_qpos_adr] - target).max()
    assert err < 0.05 and not r.diverged.any()


def test_object_force_accelerates_a_free_object(scene):
    w = 2
    q = np.zeros((w, 16))
    state = State.initial(scene.model, scene.initial_qpos(q, root_pos=[0.0, 0.0, 0.5]), ctrl=q, mocap_pos=np.array([[[0.0, 0.0, 0.5]]] * w))
    force = np.array([[1.0, 0, 0], [0, 0, -2.0]])  # 1 N and 2 N on 0.1 kg for 0.2 s
    r = make_backend("cpu").run(scene, Schedule((Phase("push", 50, object_force=force),)), state)
    a = scene.object_qpos_adr
    t = 50 * scene.model.opt.timestep
    expected = 0.5 * (force / 0.1) * t**2
    assert np.allclose(r.final.qpos[:, a : a + 3], expected, rtol=0.05, atol=1e-4)


def test_forking_continues_exactly(scene):
    """Running 2 x 50 steps with a fork in between equals running 100 steps.

    Equal to the solver's tolerance: the constraint solver's warm start does not cross runs.
    """
    q = np.zeros((1, 16))
    state = State.initial(scene.model, scene.initial_qpos(q, root_pos=[0.0, 0.0, 0.5]), ctrl=q, mocap_pos=np.array([[[0.0, 0.0, 0.5]]]))
    be = make_backend("cpu")
    push = lambda n, w: Schedule((Phase("p", n, object_force=np.tile([0.3, 0.2, 0.1], (w, 1))),))  # noqa: E731
    full = be.run(scene, push(100, 1), state).final
    half = be.run(scene, push(50, 1), state).final.repeat(3)
    rest = be.run(scene, push(50, 3), half).final
    assert np.allclose(rest.qpos, full.qpos, atol=1e-5)
    assert np.allclose(rest.qpos[0], rest.qpos[2], atol=1e-12)  # the three forks are identical


def test_a_loop_runs_its_rule_between_blocks_like_separate_runs(scene):
    """A Loop equals its blocks run one call each, the rule's numpy formula between them.

    Equal to the solver's tolerance (its warm start does not cross runs, as in forking).
    """
    import dataclasses

    rule, state, inputs, carry = loop_case(scene)
    be = make_backend("cpu")
    out = be.run(scene, Schedule((Phase("settle", 5), Loop("pull", 4, 25, rule, inputs=inputs, carry=carry))), state)
    assert out.record_phase == ["settle", "pull"] and out.steps == 5 + 100
    assert out.carry["blocks"].tolist() == [4, 4]
    assert np.allclose(out.carry["root"], carry["root"] + 4 * inputs["step"])

    s = be.run(scene, Schedule((Phase("settle", 5),)), state).final
    c = carry
    for k in range(4):
        writes, c = rule(np, k, {"qpos": s.qpos}, inputs, c)
        s = dataclasses.replace(s, ctrl=writes["ctrl"], mocap_pos=writes["mocap_pos"])
        s = be.run(scene, Schedule((Phase("block", 25, xfrc=writes["xfrc"]),)), s).final
    assert np.allclose(out.final.qpos, s.qpos, atol=1e-5)
    assert np.allclose(out.final.ctrl, s.ctrl) and np.allclose(out.final.mocap_pos, s.mocap_pos)
    a = scene.object_qpos_adr
    moved = out.final.qpos[:, a : a + 3] - state.qpos[:, a : a + 3]
    assert (np.sign(moved[0, 0]), np.sign(moved[1, 1])) == (1.0, -1.0)  # the springs pulled it


def test_loop_inputs_must_have_one_row_per_world(scene):
    rule, state, inputs, carry = loop_case(scene)
    bad = {**inputs, "target": inputs["target"][:1]}
    with pytest.raises(ValueError, match="input 'target' has shape"):
        make_backend("cpu").run(scene, Schedule((Loop("pull", 2, 5, rule, inputs=bad, carry=carry),)), state)
    with pytest.raises(ValueError, match="iterations and steps must be positive"):
        Loop("pull", 0, 5, rule)
    assert phase_xfrc(scene, Phase("p", 1), 2).shape == (2, scene.model.nbody, 6)


def test_world_params_change_the_physics_per_world(scene):
    """A heavier object in world 1 moves less under the same force."""
    p = nominal(2)
    p.object_mass[1] = 0.4
    fields = world_fields(scene, p)
    assert fields["body_mass"][1, scene.object_body] == pytest.approx(0.4)
    q = np.zeros((2, 16))
    state = State.initial(scene.model, scene.initial_qpos(q, root_pos=[0.0, 0.0, 0.5]), ctrl=q, mocap_pos=np.array([[[0.0, 0.0, 0.5]]] * 2))
    r = make_backend("cpu").run(scene, Schedule((Phase("push", 50, object_force=np.tile([1.0, 0, 0], (2, 1))),)), state, params=p)
    a = scene.object_qpos_adr
    x = r.final.qpos[:, a]
    assert x[1] == pytest.approx(x[0] / 4, rel=0.05)


def test_bad_phase_shapes_are_rejected(scene):
    state = State.initial(scene.model, scene.initial_qpos(np.zeros((2, 16))), ctrl=np.zeros(16))
    with pytest.raises(ValueError, match="ctrl has shape"):
        make_backend("cpu").run(scene, Schedule((Phase("x", 10, ctrl=np.zeros((3, 16))),)), state)
    with pytest.raises(ValueError, match="multiple of record_every"):
        Phase("x", 10, record_every=3)


def test_hand_root_starts_at_its_mocap_pose_and_follows_it(scene):
    """The root's free joint is put at the mocap pose, and a moving mocap carries the hand."""
    q = np.zeros((1, 16))
    pos = np.array([[[0.1, -0.2, 0.3]]])
    state = State.initial(scene.model, scene.initial_qpos(q), ctrl=q, mocap_pos=pos)
    r = scene.root_qpos_adr
    assert np.allclose(state.qpos[0, r : r + 3], pos[0, 0])
    lifted = pos + np.array([0.0, 0.0, 0.1])
    out = make_backend("cpu").run(scene, Schedule((Phase("lift", 250, mocap_pos=lifted), Phase("hold", 100))), state).final
    assert np.allclose(out.qpos[0, r : r + 3], lifted[0, 0], atol=1e-3)


def test_mjx_batch_buckets_fit_with_bounded_padding():
    from dexfactory.sim.mjx import bucket

    sizes = [bucket(w) for w in range(1, 5000)]
    assert all(b >= w for w, b in zip(range(1, 5000), sizes))
    assert all(b < max(65, 3 * w // 2 + 1) for w, b in zip(range(1, 5000), sizes))  # padding under half
    assert len(set(sizes)) <= 16  # a handful of compiled sizes
    assert bucket(5, minimum=1) == 6 and bucket(64, minimum=1) == 64 and bucket(3) == 64


def test_padded_batches_cover_every_row_in_few_sizes():
    from dexfactory.batching import padded_batches

    sizes = set()
    for n in range(1, 10_000, 37):
        seen = []
        for idx, keep in padded_batches(n, 64, 1024):
            sizes.add(len(idx))
            seen.extend(idx[:keep].tolist())
            assert idx.max() < n
        assert seen == list(range(n))
    assert sizes == {64, 256, 1024}


def test_compile_cache_defaults_and_opt_out(monkeypatch, tmp_path):
    """Jobs and the mjx engine turn on JAX's persistent compile cache (a resumed job loads its
    compiled phases) unless the user chose a cache dir or set DEXFACTORY_JAX_CACHE to ''."""
    import jax

    from dexfactory.compile_cache import enable_compile_cache

    before = jax.config.jax_compilation_cache_dir
    try:
        jax.config.update("jax_compilation_cache_dir", None)
        monkeypatch.setenv("DEXFACTORY_JAX_CACHE", "")
        assert enable_compile_cache() is None and not jax.config.jax_compilation_cache_dir
        monkeypatch.setenv("DEXFACTORY_JAX_CACHE", str(tmp_path))
        assert enable_compile_cache() == str(tmp_path) == jax.config.jax_compilation_cache_dir
        monkeypatch.setenv("DEXFACTORY_JAX_CACHE", str(tmp_path / "other"))
        assert enable_compile_cache() == str(tmp_path)  # a directory already in use stays
    finally:
        jax.config.update("jax_compilation_cache_dir", before)


def test_warp_kernels_build_for_a_gpu_on_this_cpu(tmp_path):
    """MJX-Warp's CUDA kernels compile for sm_90 here, with no GPU, into a kernel cache laid
    out as a GPU run looks it up (module directory, ``.sm90.cubin``, metadata)."""
    if importlib.util.find_spec("warp") is None:
        pytest.skip("warp-lang is not installed")
    from dexfactory.scene.hands import load_hand
    from dexfactory.scene.objects import get_object
    from dexfactory.warp_kernels import build_warp_kernels

    done = []
    built = build_warp_kernels(load_hand("allegro"), [get_object("tennis_ball")], arch=90, cache_dir=tmp_path,
                               select=lambda name: name.endswith("_src.support"), on_module=done.append)
    assert done and all(name.endswith("_src.support") for name in done)
    assert built and all(p.suffix == ".cubin" and ".sm90" in p.name and p.exists() for p in built)
    assert all(p.parent.parent == tmp_path and list(p.parent.glob("*.meta")) for p in built)


def test_engines_come_from_the_registry_and_meet_the_backend_contract(scene):
    """make_backend finds registered engines by name; an unknown name lists the known ones."""
    from dexfactory.errors import UnknownNameError
    from dexfactory.sim import Backend, backend_names, register_backend
    from dexfactory.sim import backend as registry
    from dexfactory.sim.cpu import CpuBackend

    cpu = make_backend("cpu", nthread=1)
    assert isinstance(cpu, Backend) and cpu.name == "cpu" and cpu.cheap_resize and cpu.compact_below == 1.0
    assert {"cpu", "mjx"} <= set(backend_names())

    class Slow(CpuBackend):  # an engine that cannot resize cheaply: the disturbance test runs whole pushes
        name = "slow-cpu"
        cheap_resize = False

    register_backend("slow-cpu", lambda **kw: Slow(**kw))
    try:
        slow = make_backend("slow-cpu", nthread=1)
        assert isinstance(slow, Backend) and slow.name == "slow-cpu"
        state = State.initial(scene.model, scene.initial_qpos(np.zeros((2, 16))), ctrl=np.zeros(16))
        sched = Schedule((Phase("hold", 5),))
        np.testing.assert_array_equal(slow.run(scene, sched, state).final.qpos, cpu.run(scene, sched, state).final.qpos)
    finally:
        registry._REGISTRY.pop("slow-cpu")
    with pytest.raises(UnknownNameError, match="unknown engine 'gpu'.*cpu, mjx"):
        make_backend("gpu")
