"""Bad input, property-based: every malformed config, object set, hand, template, preset, grasp
file, shard or mesh ends in a DexfactoryError naming the file (the CLI's exit 2), never a
traceback from inside a loader; and a command given a broken input writes nothing to --out.

Each case mutates a real shipped file (a key deleted, a value replaced by an arbitrary one, a
key added, the text cut short or spliced with junk) and loads it with the loader the commands
use. ``max_examples`` is small and no MuJoCo model is compiled in the loop except the hand's
own (the hand loader is what is under test there).
"""

from __future__ import annotations

import copy
import itertools
import math
import os
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from dexfactory.errors import DexfactoryError
from dexfactory.resources import tree

# CI runs a few examples per input, derandomised; DEXFACTORY_HYPOTHESIS_EXAMPLES=500 hunts longer.
EXAMPLES = int(os.environ.get("DEXFACTORY_HYPOTHESIS_EXAMPLES", 25))
SETTINGS = settings(max_examples=EXAMPLES, deadline=None, derandomize=EXAMPLES <= 25,
                    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
_names = itertools.count()

# Arbitrary YAML values: what a typo, a wrong paste or a wrong type puts in a field.
leaf = st.one_of(st.none(), st.booleans(), st.integers(-10**12, 10**12),
                 st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12),
                 st.sampled_from(["", "nan", "-1", "all", "/nonexistent", "0x10", "~"]))
value = st.recursive(leaf, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                   st.dictionaries(st.text(max_size=6), inner, max_size=3)),
                     max_leaves=6)


def _paths(doc, prefix=()):
    """Every key/index path into a nested YAML document."""
    yield prefix
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc[:3]):  # the first few list items stand for the rest
            yield from _paths(v, prefix + (i,))


@st.composite
def mutated(draw, doc):
    """``doc`` with one structural mutation, or its YAML text damaged; returns the file text."""
    kind = draw(st.sampled_from(["replace", "delete", "add", "truncate", "splice"]))
    if kind in ("truncate", "splice"):
        text = yaml.safe_dump(doc, sort_keys=False)
        cut = draw(st.integers(0, len(text) - 1))
        junk = draw(st.sampled_from(["", ":", "- [", "{", "\t", "\x00", "key: [1, 2", "'", "*x"])) if kind == "splice" else ""
        return text[:cut] + junk
    doc = copy.deepcopy(doc)
    paths = [p for p in _paths(doc) if p]
    path = draw(st.sampled_from(paths))
    parent = doc
    for k in path[:-1]:
        parent = parent[k]
    if kind == "replace":
        parent[path[-1]] = draw(value)
    elif kind == "delete":
        del parent[path[-1]]
    else:
        target = parent if isinstance(parent, dict) else doc
        target[draw(st.text(min_size=1, max_size=8))] = draw(value)
    return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True)


def _write(tmp_path: Path, text: str, name: str) -> Path:
    # A fresh name each example: loaders that cache per (path, mtime) must see the new text.
    path = tmp_path / f"{next(_names)}-{name}"
    path.write_text(text)
    return path


def _loads_or_user_error(fn, *args, **kwargs):
    """Run a loader: it may succeed (the mutation kept the file valid) or raise a DexfactoryError
    whose message names something; any other exception fails the test (it escapes from inside)."""
    try:
        return fn(*args, **kwargs)
    except DexfactoryError as exc:
        assert str(exc).strip(), "a DexfactoryError with an empty message"
        return None


HOUSEHOLD = yaml.safe_load((tree("scenes") / "objects" / "household.yaml").read_text())
SMALL_SET = dict(HOUSEHOLD, name="small", objects=HOUSEHOLD["objects"][:2])
TEMPLATE_FILE = tree("scenes") / "templates" / "allegro" / "24_tip_pinch.yaml"
TEMPLATE = yaml.safe_load(TEMPLATE_FILE.read_text())
HAND_DIR = tree("scenes") / "hands" / "allegro"
HAND = yaml.safe_load((HAND_DIR / "hand.yaml").read_text())
GRASPS = yaml.safe_load((tree("scenes") / "grasps" / "examples.yaml").read_text())
GRASPS_SMALL = {"grasps": GRASPS["grasps"][:2]}
CONFIG = {"hand": "allegro", "objects": "household", "types": "11,24", "n": 50, "replicas": 1, "max_rounds": 2,
          "candidates_per_round": 24, "refine": {"scale_range": [0.9, 1.1], "scale_step": 0.05},
          "growth": {"per_type": 2}, "align": {"steps": 40, "keep_per_pair": 8}}


@given(text=mutated(CONFIG))
@SETTINGS
def test_malformed_job_config_is_a_user_error(tmp_path, text):
    from dexfactory.synth.config import load_config

    _loads_or_user_error(load_config, _write(tmp_path, text, "job.yaml"))


@given(text=mutated(SMALL_SET))
@SETTINGS
def test_malformed_object_set_is_a_user_error(tmp_path, text):
    from dexfactory.scene.objects import load_object_set

    objs = _loads_or_user_error(load_object_set, _write(tmp_path, text, "objects.yaml"))
    for obj in objs or ():  # what every stage asks of a loaded object
        assert obj.nominal_size > 0 and obj.mass > 0 and math.isfinite(obj.nominal_size)


@given(text=mutated(TEMPLATE))
@SETTINGS
def test_malformed_template_is_a_user_error(tmp_path, allegro, text):
    from dexfactory.synth.templates import check_template, read_template

    path = _write(tmp_path, text, "24_tip_pinch.yaml")
    tpl = _loads_or_user_error(read_template, path)
    if tpl is not None:
        _loads_or_user_error(check_template, tpl, allegro, str(path))


@given(text=mutated(dict(HAND, mjcf=str(HAND_DIR / HAND["mjcf"]))))
@settings(SETTINGS, max_examples=max(15, EXAMPLES // 4))
def test_malformed_hand_yaml_is_a_user_error(tmp_path, text):
    from dexfactory.scene.hands import load_hand

    d = tmp_path / f"hand{next(_names)}"
    d.mkdir()
    (d / "hand.yaml").write_text(text)
    _loads_or_user_error(load_hand, d)


@given(text=mutated(GRASPS_SMALL))
@SETTINGS
def test_malformed_grasp_file_is_a_user_error(tmp_path, text):
    from dexfactory.validate.grasp_files import load_grasp_file

    _loads_or_user_error(load_grasp_file, _write(tmp_path, text, "grasps.yaml"))


@given(text=mutated(yaml.safe_load((tree("randomization") / "default.yaml").read_text())))
@SETTINGS
def test_malformed_randomization_preset_is_a_user_error(tmp_path, text):
    from dexfactory.randomize import load_preset

    _loads_or_user_error(load_preset, _write(tmp_path, text, "preset.yaml"))


@pytest.fixture(scope="module")
def shard_job(tmp_path_factory):
    from test_shards import fake_rows

    from dexfactory.data import ShardStore

    out = tmp_path_factory.mktemp("shard") / "job"
    cols, params = fake_rows(4, np.random.default_rng(0))
    ShardStore.open(out, {"n": 4}).append(cols, params, round=0, chunk=0)
    return out


@given(data=st.data())
@SETTINGS
def test_damaged_shard_is_a_data_error(tmp_path, shard_job, data):
    # Read through its job directory: the manifest's checksum refuses a damaged shard before
    # HDF5 parses it (a flipped byte in HDF5 metadata can make h5py loop for minutes).
    import shutil

    from dexfactory.data import open_grasps

    job = tmp_path / f"job{next(_names)}"
    shutil.copytree(shard_job, job)
    shard = job / "grasps-00000.h5"
    raw = bytearray(shard.read_bytes())
    kind = data.draw(st.sampled_from(["truncate", "flip", "zero"]))
    at = data.draw(st.integers(0, len(raw) - 1))
    if kind == "truncate":
        raw = raw[:at]
    elif kind == "flip":
        raw[at] ^= data.draw(st.integers(1, 255))
    else:
        raw[at:at + 512] = bytes(len(raw[at:at + 512]))
    assume(bytes(raw) != shard.read_bytes())  # zeroing zeros changes nothing
    shard.write_bytes(bytes(raw))
    with pytest.raises(DexfactoryError, match="grasps-00000.h5"):
        open_grasps(job)


@given(data=st.data())
@SETTINGS
def test_damaged_manifest_is_reported_not_raised_from_inside(tmp_path, shard_job, data):
    # `dexfactory check` walks whatever the manifest holds; readers refuse it with a DataError.
    import json
    import shutil

    from dexfactory.data import open_grasps
    from dexfactory.data.integrity import check_run

    job = tmp_path / f"job{next(_names)}"
    shutil.copytree(shard_job, job)
    manifest = json.loads((job / "manifest.json").read_text())
    text = data.draw(mutated(manifest))
    try:
        doc = yaml.safe_load(text)  # the mutation as JSON, when it still parses
        (job / "manifest.json").write_text(json.dumps(doc, default=str))
    except (yaml.YAMLError, ValueError, TypeError):
        (job / "manifest.json").write_text(text)
    _loads_or_user_error(check_run, job)
    _loads_or_user_error(open_grasps, job)


@given(text=st.one_of(st.text(max_size=200), st.sampled_from(["v 0 0 0\nv 1 0 0\nf 1 2 3\n", "v 0 0 0\n", "solid x\n",
                                                             "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\n"])),
       suffix=st.sampled_from([".obj", ".stl", ".ply", ".off"]))
@SETTINGS
def test_malformed_mesh_is_a_user_error(tmp_path, text, suffix):
    from dexfactory.scene.meshes import import_mesh

    _loads_or_user_error(import_mesh, _write(tmp_path, text, "mesh" + suffix))


# ---------------------------------------------------------------------------------------------
# nothing written to --out before the inputs validate


def _cli(args):
    from dexfactory.cli import _add_stage_apps, app

    _add_stage_apps()
    return CliRunner().invoke(app, [str(a) for a in args])


@given(text=mutated(SMALL_SET))
@settings(SETTINGS, max_examples=max(10, EXAMPLES // 10))
def test_synth_with_a_broken_object_set_exits_2_and_writes_nothing(tmp_path, text):
    from dexfactory.scene.objects import load_object_set

    objects = _write(tmp_path, text, "objects.yaml")
    assume(_loads_or_user_error(load_object_set, objects) is None)  # broken: the loader refuses it
    out = tmp_path / f"out{next(_names)}"
    res = _cli(["synth", "--out", out, "--objects", objects, "--types", "24", "--n", "1", "--quiet"])
    assert res.exit_code == 2, res.output
    assert not out.exists()


def test_every_job_command_refuses_broken_inputs_before_touching_out(tmp_path):
    broken = tmp_path / "broken.yaml"
    broken.write_text("objects: [ {id: x, parts: oops} ]\n")
    cases = {
        "synth-objects": ["synth", "--objects", broken, "--types", "24", "--n", "1", "--quiet"],
        "synth-config": ["synth", "--config", broken, "--quiet"],
        "synth-hand": ["synth", "--hand", tmp_path / "no-such-hand", "--quiet"],
        "synth-types": ["synth", "--types", "99", "--quiet"],
    }
    from example_job import write_example_job

    job = write_example_job(tmp_path / "job")
    cases |= {
        "episodes-preset": ["episodes", "--from", job, "--n", "1", "--randomization", "no-such-preset"],
        "episodes-source": ["episodes", "--from", tmp_path, "--n", "1"],
        "train-data": ["train", "--data", tmp_path / "no-such-job", "--quiet"],
    }
    for name, args in cases.items():
        out = tmp_path / name
        res = _cli(args + ["--out", out])
        # Commands that catch it themselves exit 2; the others leave it to dexfactory.cli.main,
        # which prints it and exits 2.
        assert res.exit_code == 2 or isinstance(res.exception, DexfactoryError), (name, res.output, res.exception)
        assert "Traceback" not in res.output, (name, res.output)
        assert not out.exists(), name
