"""The `dexfactory` command, run as a user would (a subprocess), including its bad-input path."""

import json
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "dexfactory.cli", *args], capture_output=True, text=True, cwd=cwd, timeout=600)


def assert_clean_error(r, *needles):
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr + r.stdout
    for n in needles:
        assert n in (r.stderr + r.stdout).replace("\n", " "), (n, r.stderr)


def test_validate_examples_prints_per_grasp_results(tmp_path):
    out = tmp_path / "results.json"
    r = run("validate", "examples", "--replicas", "1", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "grasps pass" in r.stdout and "match their expected label" in r.stdout
    data = json.loads(out.read_text())
    assert len(data["results"]) >= 10
    assert all(d["success"] == d["expected_success"] for d in data["results"])


def test_scenes_list_and_show_hand_and_object(tmp_path):
    r = run("scenes", "list")
    assert r.returncode == 0 and "allegro" in r.stdout and "leap" in r.stdout and "tennis_ball" in r.stdout
    for name in ("allegro", "mug"):
        png = tmp_path / f"{name}.png"
        r = run("scenes", "show", name, "--out", str(png))
        assert r.returncode == 0, r.stderr
        img = Image.open(png)
        assert img.size[0] > img.size[1] > 100
        assert len(np.unique(np.asarray(img.convert("L")))) > 20  # something was drawn


def test_unknown_hand_or_object(tmp_path):
    assert_clean_error(run("scenes", "show", "robotiq_hand"), "neither a hand", "allegro")


def test_malformed_hand_yaml(tmp_path):
    import shutil

    from dexfactory.resources import tree

    bad = tmp_path / "badhand"
    shutil.copytree(tree("scenes") / "hands" / "allegro", bad)
    text = (bad / "hand.yaml").read_text().replace("lower: -0.196, upper: 1.61", "lower: 1.9, upper: 1.61", 1)
    (bad / "hand.yaml").write_text(text)
    assert_clean_error(run("scenes", "show", str(bad)), "hand.yaml")
    (bad / "hand.yaml").write_text("name: [unclosed\n")
    assert_clean_error(run("scenes", "show", str(bad)), "hand.yaml")


@pytest.mark.parametrize("content,needle", [("", "face"), ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "watertight")])
def test_broken_meshes(tmp_path, content, needle):
    mesh = tmp_path / "broken.obj"
    mesh.write_text(content)
    r = run("scenes", "show", str(mesh), "--out", str(tmp_path / "x.png"))
    assert_clean_error(r, "broken.obj")
    assert needle in (r.stderr + r.stdout).lower()


def test_randomisation_range_min_above_max(tmp_path):
    bad = tmp_path / "bad_preset.yaml"
    bad.write_text("name: bad\nfriction: {min: 0.9, max: 0.2}\n")
    assert_clean_error(run("validate", "examples", "--randomization", str(bad)), "bad_preset.yaml", "friction")


def test_bad_grasp_file(tmp_path):
    f = tmp_path / "grasps.yaml"
    f.write_text("grasps:\n  - {hand: allegro, object: tennis_ball}\n")
    assert_clean_error(run("validate", str(f)), "grasps.yaml", "root_pos")
    assert_clean_error(run("validate", str(tmp_path / "missing.yaml")), "missing.yaml")
