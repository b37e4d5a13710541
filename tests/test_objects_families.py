"""Procedural object families (dexfactory/scene/families.py, `dexfactory objects generate`):
deterministic, graspable, ordinary object sets that load and assemble into MuJoCo scenes, and a
stable held-out split."""

from __future__ import annotations

import subprocess
import sys
import time

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

from dexfactory.errors import ConfigError
from dexfactory.scene.assemble import assemble
from dexfactory.scene.families import (
    FAMILIES,
    MAX_EXTENT,
    MAX_SMALLEST_EXTENT,
    MIN_EXTENT,
    generate_object,
    generate_objects,
    holdout_split,
    superquadric_vertices,
)
from dexfactory.scene.objects import load_object_set, write_object_set
from dexfactory.scene.objects_cli import app

N = 1000


@pytest.fixture(scope="module")
def generated():
    t0 = time.process_time()  # CPU time: the machine's other jobs do not count
    objects = generate_objects(N, seed=0)
    return objects, time.process_time() - t0


@pytest.fixture(scope="module")
def written(tmp_path_factory, generated):
    path = tmp_path_factory.mktemp("proc") / "objects.yaml"
    return write_object_set(path, generated[0])


def test_generation_is_deterministic_fast_and_distinct(generated):
    objects, seconds = generated
    assert seconds < 20  # about 2 CPU-seconds
    assert generate_objects(N, seed=0) == objects
    other = generate_objects(200, seed=1)
    assert all(a["parts"] != b["parts"] for a, b in zip(objects, other))
    assert len({o["id"] for o in objects}) == N
    assert len({repr(o["parts"]) for o in objects}) == N  # every object its own shape
    # object i is index i // F of family i % F, whatever n is
    f = len(FAMILIES)
    assert objects[f + 2] == generate_object(list(FAMILIES)[2], 0, 1)
    assert generate_objects(20, seed=0) == objects[:20]
    assert generate_objects(4, seed=0, families=["proc_mug"])[3] == generate_object("proc_mug", 0, 3)


def test_every_object_loads_is_graspable_and_has_its_family_mass(generated, written):
    objects, _ = generated
    loaded = load_object_set(written)
    assert [o.id for o in loaded] == [o["id"] for o in objects]
    categories = {o.category for o in loaded}
    assert categories == set(FAMILIES) and len(categories) >= 5
    for obj in loaded:
        lo, hi = obj.bounds()
        edges = hi - lo
        assert np.allclose((lo + hi) / 2, 0.0, atol=2e-5), obj.id  # frame at the bounding-box centre
        assert obj.nominal_size == pytest.approx(edges.max(), abs=2e-5), obj.id
        assert MIN_EXTENT <= edges.max() <= MAX_EXTENT and edges.min() <= MAX_SMALLEST_EXTENT, (obj.id, edges)
        volume = sum(p.volume() for p in obj.parts)
        assert obj.mass == pytest.approx(FAMILIES[obj.category].density * volume, rel=1e-3), obj.id
        assert all(p.kind != "mesh" or len(p.vertices) <= 64 for p in obj.parts)
    assert sum(len(o.parts) > 1 for o in loaded) >= 3 * N // len(FAMILIES)  # mugs, bottles, T-handles


def test_one_object_per_family_builds_a_hand_scene_that_steps(written, allegro):
    loaded = load_object_set(written)
    for family in FAMILIES:
        obj = next(o for o in loaded if o.category == family)
        scene = assemble(allegro, obj, object_mass=obj.mass)
        model = scene.model
        data = mujoco.MjData(model)
        data.qpos[scene.object_qpos_adr + 2] = 0.3  # object away from the hand
        mujoco.mj_step(model, data, nstep=20)
        assert np.isfinite(data.qpos).all(), family
        obj_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "object")
        assert model.body_mass[obj_body] == pytest.approx(obj.mass, rel=1e-4), family
        assert sum(model.geom_bodyid == obj_body) >= len(obj.parts), family


def test_superquadric_with_unit_exponents_is_an_ellipsoid():
    radii = np.array([0.02, 0.03, 0.045])
    pts = superquadric_vertices(radii, 1.0, 1.0)
    assert len(pts) <= 64
    assert np.allclose(((pts / radii) ** 2).sum(1), 1.0)
    assert np.allclose(pts.max(0), radii) and np.allclose(pts.min(0), -radii)
    boxy = superquadric_vertices(radii, 0.2, 0.2)  # low exponents push points to the box corners
    assert np.abs(boxy / radii).max(1).min() > 0.7


def test_holdout_split_is_disjoint_complete_and_stable(generated):
    objects, _ = generated
    train, held = holdout_split(objects, 0.33)
    ids_t, ids_h = {o["id"] for o in train}, {o["id"] for o in held}
    assert not ids_t & ids_h and len(ids_t | ids_h) == N
    assert 0.28 < len(held) / N < 0.38
    assert len({o["category"] for o in held}) == len(FAMILIES)
    # an object's side depends on its id only: a smaller set splits the same way
    small_t, small_h = holdout_split(objects[:300], 0.33)
    assert {o["id"] for o in small_h} == ids_h & {o["id"] for o in objects[:300]}
    assert {o["id"] for o in small_t} <= ids_t
    with pytest.raises(ConfigError, match="between 0 and 1"):
        holdout_split(objects, 1.0)


def test_cli_writes_train_and_heldout_and_rejects_bad_arguments(tmp_path):
    out = tmp_path / "split"
    r = CliRunner().invoke(app, ["generate", "--n", "60", "--seed", "3", "--families", "proc_mug,proc_bottle",
                                 "--holdout", "0.33", "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in out.iterdir()) == ["heldout.yaml", "train.yaml"]
    train, held = load_object_set(out / "train.yaml"), load_object_set(out / "heldout.yaml")
    assert len(train) + len(held) == 60 and {o.category for o in train} == {"proc_mug", "proc_bottle"}
    assert "never tune" in (out / "heldout.yaml").read_text()
    for args, needle in ((["--families", "proc_cup"], "unknown object family 'proc_cup'"),
                         (["--holdout", "1.5"], "--holdout 1.5"),
                         (["--n", "0"], "--n 0"),
                         (["--n", "1", "--holdout", "0.5"], "one side of the split is empty")):
        bad = tmp_path / "bad"
        r = CliRunner().invoke(app, ["generate", "--out", str(bad), *args])
        assert r.exit_code == 2 and needle in r.output, (args, r.output)
        assert not bad.exists() and not list(tmp_path.glob(".bad*"))
    r = CliRunner().invoke(app, ["generate", "--n", "5", "--out", str(out)])
    assert r.exit_code == 2 and "already exists" in r.output
    assert sorted(p.name for p in out.iterdir()) == ["heldout.yaml", "train.yaml"]


def test_objects_group_is_wired_into_the_dexfactory_command(tmp_path):
    r = subprocess.run([sys.executable, "-m", "dexfactory.cli", "objects", "generate", "--n", "3", "--out", str(tmp_path / "s")],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert len(load_object_set(tmp_path / "s" / "objects.yaml")) == 3
