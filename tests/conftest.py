"""Shared fixtures: hands, objects and the bundled example grasps (real files, real physics)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
# XLA's multi-threaded Eigen pool on the CPU can wedge on large vmapped graphs (every thread
# parked, the result never ready; seen here on MJX-JAX's vmapped step with 2 cores): run it
# single-threaded in tests. Set before jax is first imported.
if "--xla_cpu_multi_thread_eigen" not in os.environ.get("XLA_FLAGS", ""):
    os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "") + " --xla_cpu_multi_thread_eigen=false").strip()


@pytest.fixture(scope="session")
def allegro():
    from dexfactory.scene.hands import load_hand

    return load_hand("allegro")


@pytest.fixture(scope="session")
def leap():
    from dexfactory.scene.hands import load_hand

    return load_hand("leap")


@pytest.fixture(scope="session")
def tennis_ball():
    from dexfactory.scene.objects import get_object

    return get_object("tennis_ball")


@pytest.fixture(scope="session")
def example_groups():
    from dexfactory.validate.grasp_files import load_grasp_file, resolve_grasp_file

    return {(g.hand, g.object): g for g in load_grasp_file(resolve_grasp_file("examples"))}


@pytest.fixture(scope="session")
def small_run(tmp_path_factory):
    """The learning check's small synthesis run (dexfactory.learn.small), made once per session
    for the generator's tests and the notebooks."""
    pytest.importorskip("flax")
    from dexfactory.learn.small import small_synth_config
    from dexfactory.synth.pipeline import run_job

    if os.environ.get("DEXFACTORY_TEST_SMALL_RUN"):  # development: reuse a run made earlier (written into)
        return Path(os.environ["DEXFACTORY_TEST_SMALL_RUN"])
    work = tmp_path_factory.mktemp("small-run")
    run_job(small_synth_config(work), work / "job")
    return work
