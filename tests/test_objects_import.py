"""`dexfactory objects import DIR`: a folder of user meshes becomes an object set of CoACD parts;
broken or ungraspable files are rejected with a reason and the rest import; bad arguments exit 2
with nothing written."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh
from typer.testing import CliRunner

from dexfactory.scene.assemble import assemble
from dexfactory.scene.objects import load_object_set
from dexfactory.scene.objects_cli import app

pytest.importorskip("coacd")


def l_shape_mm() -> trimesh.Trimesh:
    """An L-shaped prism, 60 x 60 x 20 mm with 20 mm arms (non-convex), in millimetres."""
    outline = np.array([(0, 0), (60, 0), (60, 20), (20, 20), (20, 60), (0, 60)], dtype=float)
    return trimesh.creation.extrude_triangulation(outline, np.array([(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 5)]), 20.0)


@pytest.fixture
def mesh_folder(tmp_path):
    folder = tmp_path / "meshes"
    (folder / "kitchen").mkdir(parents=True)
    l_shape_mm().export(folder / "bracket.obj")
    trimesh.creation.icosphere(subdivisions=3, radius=30.0).export(folder / "kitchen" / "ball.stl")  # 60 mm
    (folder / "broken.ply").write_text("ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n")
    return folder


def invoke(*args):
    return CliRunner().invoke(app, ["import", *map(str, args)])


def test_folder_imports_the_good_meshes_and_names_the_broken_one(mesh_folder, tmp_path, allegro):
    out = tmp_path / "set"
    r = invoke(mesh_folder, "--units", "mm", "--category", "workshop", "--out", out)
    assert r.exit_code == 0, r.output
    assert "broken.ply" in r.output and "rejected" in r.output
    objects = {o.id: o for o in load_object_set(out / "objects.yaml")}
    assert set(objects) == {"bracket", "ball"}
    bracket, ball = objects["bracket"], objects["ball"]
    assert {bracket.category, ball.category} == {"workshop"}
    assert len(bracket.parts) > 1 and all(p.kind == "mesh" and len(p.vertices) <= 64 for p in bracket.parts)
    # metres, centred: the L's bounding box is 60 x 60 x 20 mm about the origin
    lo, hi = bracket.bounds()
    assert np.allclose(hi - lo, [0.06, 0.06, 0.02], atol=1e-3) and np.allclose(lo + hi, 0.0, atol=1e-3)
    assert bracket.nominal_size == pytest.approx(0.06, abs=1e-3)
    # the notch of the L stays empty (one hull would fill it); the arms are solid
    notch, arm = np.array([[0.015, 0.015, 0.0]]), np.array([[-0.02, 0.0, 0.0]])
    assert bracket.signed_distance(notch)[0] > 0.005 and bracket.signed_distance(arm)[0] < 0
    assert bracket.mass == pytest.approx(500.0 * 4e-5, rel=1e-6)  # default density x mesh volume
    assert ball.nominal_size == pytest.approx(0.06, abs=1e-3) and len(ball.parts) >= 1
    assert len(assemble(allegro, bracket).model.geom_bodyid) > len(bracket.parts)

    report = json.loads((out / "report.json").read_text())
    assert {row["file"] for row in report["imported"]} == {"bracket.obj", "kitchen/ball.stl"}
    (rej,) = report["rejected"]
    assert rej["file"] == "broken.ply" and rej["reason"] == "unreadable"
    bracket_row = next(row for row in report["imported"] if row["id"] == "bracket")
    assert bracket_row["parts"] == len(bracket.parts) and bracket_row["size_mm"] == pytest.approx([60, 60, 20], abs=1)
    md = (out / "report.md").read_text()
    assert "broken.ply" in md and "unreadable" in md and "| bracket.obj | bracket |" in md


def test_wrong_units_reject_everything_and_write_nothing(mesh_folder, tmp_path):
    out = tmp_path / "set"
    r = invoke(mesh_folder, "--units", "m", "--out", out)  # 60 m objects
    assert r.exit_code == 2, r.output
    assert "too_big" in r.output and "no mesh imported" in r.output
    assert not out.exists() and not list(tmp_path.glob(".set*"))


@pytest.mark.parametrize("args, needle", [
    (["--units", "inch"], "--units 'inch'"),
    (["--units", "mm", "--density", "-1"], "--density -1"),
    (["--units", "mm", "--category", "my cups"], "--category 'my cups'"),
])
def test_bad_arguments_exit_2(mesh_folder, tmp_path, args, needle):
    out = tmp_path / "set"
    r = invoke(mesh_folder, *args, "--out", out)
    assert r.exit_code == 2 and needle in r.output, r.output
    assert not out.exists()


def test_missing_or_empty_folder_and_existing_out_exit_2(tmp_path, mesh_folder):
    r = invoke(tmp_path / "nope", "--units", "mm", "--out", tmp_path / "a")
    assert r.exit_code == 2 and "not a directory" in r.output
    (tmp_path / "empty").mkdir()
    r = invoke(tmp_path / "empty", "--units", "mm", "--out", tmp_path / "a")
    assert r.exit_code == 2 and "holds no files" in r.output
    (tmp_path / "taken").mkdir()
    r = invoke(mesh_folder, "--units", "mm", "--out", tmp_path / "taken")
    assert r.exit_code == 2 and "already exists" in r.output
    assert not (tmp_path / "a").exists() and list((tmp_path / "taken").iterdir()) == []


def test_missing_coacd_is_one_install_hint(mesh_folder, tmp_path, monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "coacd" else real(name, *a))
    r = invoke(mesh_folder, "--units", "mm", "--out", tmp_path / "set")
    assert r.exit_code == 2 and "pip install coacd" in r.output and r.output.count("coacd") <= 3, r.output
    assert not (tmp_path / "set").exists()
