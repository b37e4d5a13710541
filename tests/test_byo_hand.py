"""Bring your own hand: templates made and kept beside the hand's hand.yaml for any number of
fingers, per-hand spec changes in YAML, the template quality gate, and jobs that name their hand
by path and content hash."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from dexfactory.errors import ConfigError, DataError
from dexfactory.resources import tree
from dexfactory.scene.hands import load_hand
from dexfactory.synth import templates as templates_module
from dexfactory.synth.templates import (HandGeometry, hand_template_dir, load_templates, read_template, template_dir,
                                        template_gate, template_paths)
from hand_copies import copy_hand, edit, gripper

PINCHES_NEEDING_MORE_FINGERS = {6, 13, 14, 20, 27}   # their spec pinches with index and middle (and ring)


def _renamed(tmp_path: Path, name: str, new: str) -> Path:
    """A shipped hand copied out of the package under another name, as a user would bring it."""
    root = copy_hand(tmp_path, name)
    edit(root / "hand.yaml", f"name: {name}", f"name: {new}")
    return root


def _own_template(root: Path, src: Path, change) -> Path:
    """``src`` (a shipped template) edited by ``change`` and put in ``root``'s own templates/."""
    data = yaml.safe_load(src.read_text())
    data["hand"] = yaml.safe_load((root / "hand.yaml").read_text())["name"]
    change(data)
    (root / "templates").mkdir(exist_ok=True)
    path = root / "templates" / src.name
    path.write_text(yaml.safe_dump(data))
    return path


def _surface_point(hand, q, body):
    """A point on ``body``'s collider surface at ``q`` and the outward normal there."""
    geo = HandGeometry(hand)
    geo.set_q(np.asarray(q))
    g = geo.body_geoms(body)[0]
    centre = geo.data.geom_xpos[g]
    pts, geoms = geo.surface_points(with_geoms=True)
    p = pts[geoms == g][0]
    n = (p - centre) / np.linalg.norm(p - centre)
    return [float(x) for x in p], [float(x) for x in n]


# ---------------------------------------------------------------------------------------------- the gate


def test_precision_template_off_the_fingertips_is_rejected_naming_type_and_finger(tmp_path):
    root = _renamed(tmp_path, "allegro", "myallegro")
    hand = load_hand(root)
    src = template_dir("allegro") / "24_tip_pinch.yaml"
    q = yaml.safe_load(src.read_text())["q"]
    point, normal = _surface_point(hand, q, "ff_medial")

    def on_medial(d):  # the index contact moved from its fingertip pad onto its medial link
        i = next(i for i, c in enumerate(d["contacts"]) if c["body"] == "ff_distal")
        d["contacts"][i] = {"body": "ff_medial", "point": point, "normal": normal}

    path = _own_template(root, src, on_medial)
    with pytest.raises(ConfigError) as err:
        load_templates(hand)
    msg = str(err.value)
    assert str(path) in msg and "type 24 Tip Pinch" in msg and "index touches with ff_medial" in msg
    assert "not its fingertip pad (ff_distal)" in msg


def test_power_template_whose_named_fingers_do_not_touch_is_rejected(tmp_path):
    root = _renamed(tmp_path, "allegro", "myallegro")
    hand = load_hand(root)
    src = template_dir("allegro") / "11_power_sphere.yaml"
    ring = set(hand.config.fingers["ring"].contact_bodies)
    _own_template(root, src, lambda d: d.update(contacts=[c for c in d["contacts"] if c["body"] not in ring]))
    with pytest.raises(ConfigError, match=r"type 11 Power Sphere: required_groups names ring, but no contact"):
        load_templates(hand)


def test_a_bad_hand_written_template_stops_the_job_with_exit_2_and_one_message(tmp_path):
    root = _renamed(tmp_path, "allegro", "myallegro")
    src = template_dir("allegro") / "11_power_sphere.yaml"
    ring = set(load_hand(root).config.fingers["ring"].contact_bodies)
    _own_template(root, src, lambda d: d.update(contacts=[c for c in d["contacts"] if c["body"] not in ring]))
    elsewhere = tmp_path / "cwd"
    elsewhere.mkdir()
    r = subprocess.run([sys.executable, "-m", "dexfactory.cli", "synth", "--hand", str(root / "hand.yaml"),
                        "--types", "11", "--n", "5", "--no-tactile", "--out", str(tmp_path / "job"), "--quiet"],
                       cwd=elsewhere, capture_output=True, text=True, timeout=300)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr and "required_groups names ring" in r.stderr
    assert not (tmp_path / "job").exists()


SHIPPED_HANDS = sorted(p.name for p in (tree("scenes") / "templates").iterdir() if p.is_dir())


@pytest.mark.parametrize("name", SHIPPED_HANDS)
def test_every_shipped_template_passes_the_gate(name):
    """Every shipped hand's templates hold their type's contacts (named groups touch, precision
    types on the thumb's and another finger's distal pads), and turning each precision template's
    contact normals around (the backs of the pads) is rejected."""
    hand = load_hand(name)
    geo = HandGeometry(hand)
    paths = template_paths(name)
    assert paths
    for path in paths:
        assert template_gate(read_template(path), hand, geo) == [], path.name
    precision = load_templates(hand, "precision")
    assert precision
    for tpl in precision:
        back = tpl.model_copy(update={"contacts": [c.model_copy(update={"normal": tuple(-x for x in c.normal)})
                                                   for c in tpl.contacts]})
        assert any("back of" in p or "thumb" in p for p in template_gate(back, hand, geo)), tpl.slug


def test_a_shipped_template_the_gate_rejects_is_an_error(tmp_path, monkeypatch):
    """The package's own templates get no leniency: a shipped precision template whose finger
    touches with its medial link stops the load (exit 2 in a job) naming file, type and finger."""
    shipped = tmp_path / "leap"
    shutil.copytree(template_dir("leap"), shipped)
    path = shipped / "24_tip_pinch.yaml"
    data = yaml.safe_load(path.read_text())
    hand = load_hand("leap")
    geo = HandGeometry(hand)
    geo.set_q(np.asarray(data["q"]))
    pad = next(c for c in data["contacts"] if c["body"] == "if_ds")
    # the index contact moved onto its medial link: the sample of that collider's surface nearest the pad
    points, geoms = geo.surface_points(with_geoms=True)
    on_md = points[np.isin(geoms, geo.body_geoms("if_md"))]
    pad.update(body="if_md", point=on_md[np.argmin(np.linalg.norm(on_md - pad["point"], axis=1))].tolist())
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    monkeypatch.setattr(templates_module, "template_dir", lambda hand_name: tmp_path / hand_name)
    assert hand_template_dir(hand) == shipped.resolve()
    with pytest.raises(ConfigError, match=r"24_tip_pinch.yaml: type 24 Tip Pinch: .*index touches with if_md"):
        load_templates(hand, [24])


# ---------------------------------------------------------------------------------------------- templates make


def test_templates_make_writes_beside_the_hand_yaml_or_to_templates_dir(tmp_path):
    """A five-finger hand out of the package: its templates go to its own directory (never into the
    package); with the Shadow's spec changes in its template_specs.yaml they are the shipped
    Shadow templates, byte for byte but the hand's name."""
    from typer.testing import CliRunner

    from dexfactory.synth.make_templates import HAND_SPECS, make_templates
    from dexfactory.synth.templates_cli import app

    root = _renamed(tmp_path, "shadow", "myhand")
    before = sorted(p.name for p in (tree("scenes") / "templates").iterdir())
    r = CliRunner().invoke(app, ["make", str(root / "hand.yaml"), "--types", "3,11"])
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in (root / "templates").iterdir()) == ["03_medium_wrap.yaml", "11_power_sphere.yaml"]
    assert sorted(p.name for p in (tree("scenes") / "templates").iterdir()) == before
    assert hand_template_dir(load_hand(root)) == (root / "templates").resolve()
    plain_11 = read_template(root / "templates" / "11_power_sphere.yaml")

    changes = {i: {k: list(v) if isinstance(v, tuple) else v for k, v in c.items()} for i, c in HAND_SPECS["shadow"].items()}
    (root / "template_specs.yaml").write_text(yaml.safe_dump({"specs": changes}))
    out = tmp_path / "elsewhere"
    paths = make_templates(str(root), out, [3, 11])
    assert [p.parent for p in paths] == [out.resolve()] * 2
    shipped = template_dir("shadow") / "03_medium_wrap.yaml"
    assert (out / "03_medium_wrap.yaml").read_text() == shipped.read_text().replace("hand: shadow", "hand: myhand")
    ref = read_template(out / "11_power_sphere.yaml").reference_object
    assert ref.pos == pytest.approx(read_template(template_dir("shadow") / "11_power_sphere.yaml").reference_object.pos)
    assert ref.pos != pytest.approx(plain_11.reference_object.pos)   # the YAML change moved the ball


def test_regenerated_shipped_templates_are_byte_identical(tmp_path):
    from dexfactory.synth.make_templates import make_templates

    for name, types in (("allegro", [11]), ("shadow", [3, 24])):
        for path in make_templates(name, tmp_path / name, types):
            assert path.read_bytes() == (template_dir(name) / path.name).read_bytes(), path.name


@pytest.mark.parametrize("keep", [{"index": "f1", "thumb": "thumb"}, {"index": "f1", "middle": "f2", "thumb": "thumb"}])
def test_grippers_of_two_and_three_fingers_get_templates_that_load(tmp_path, keep):
    from dexfactory.scene.check import check_hand
    from dexfactory.synth.make_templates import make_templates

    root = gripper(tmp_path, keep)
    assert check_hand(root).ok
    rejected = {}
    paths = make_templates(str(root), on_reject=lambda t, p: rejected.setdefault(t.feix_id, p))
    hand = load_hand(root)
    loaded = load_templates(hand)   # the gate in error mode: every written template passes it
    ids = {t.feix_id for t in loaded}
    assert len(paths) == len(loaded) >= 8
    assert {24, 9, 16, 2, 3} <= ids
    fingers = len(keep) - 1
    missing = PINCHES_NEEDING_MORE_FINGERS if fingers == 1 else {6, 13, 27}
    assert not ids & missing and not set(rejected) & missing
    assert (14 in ids) == (fingers == 2)
    assert all(set(t.required_groups) <= set(hand.contact_groups()) for t in loaded)
    # the Allegro's thumb base swallows the shared large-diameter cylinder: rejected, named
    assert "th_base" in rejected[1][0] and "template_specs.yaml" in rejected[1][0]


def test_template_specs_yaml_changes_adds_and_skips_types(tmp_path):
    from dexfactory.synth.make_templates import HAND_SPECS, hand_specs, make_templates

    root = gripper(tmp_path, {"index": "f1", "middle": "f2", "thumb": "thumb"})
    large = {k: list(v) if isinstance(v, tuple) else v for k, v in HAND_SPECS["allegro"][1].items()}
    (root / "template_specs.yaml").write_text(yaml.safe_dump({
        "specs": {1: large, 10: {"kind": "capsule", "size": [0.034, 0.012], "fingers": {"f1": "wrap", "f2": "wrap"},
                                 "pos": [0.0, 0.0, 0.034], "axis": [0.0, 0.0, 1.0]}},
        "skip": [16]}))
    specs = {s.feix_id: s for s in hand_specs(load_hand(root))}
    assert 16 not in specs and specs[10].kind == "capsule" and specs[1].size == (0.039, 0.09)
    paths = make_templates(str(root), types=[1])
    assert [p.name for p in paths] == ["01_large_diameter.yaml"]   # the Allegro's change lifts it off the thumb base

    for bad, needle in (({"specs": {1: {"sizes": [0.03]}}}, "specs.1.sizes"),
                        ({"specs": {11: {"fingers": {"index": "wrap"}}}}, "specs.11.fingers': ['index']"),
                        ({"specs": {11: {"place": "pad:f9"}}}, "specs.11.place"),
                        ({"specs": {11: {"thumb": "dir:1,0"}}}, "specs.11.thumb"),
                        ({"specs": {10: {"size": [0.03]}}}, "a new one needs kind, fingers"),
                        ({"specs": {2: {"size": [0.03]}}}, "specs.2.size': a capsule takes 2 sizes"),
                        ({"skip": [7]}, "field 'skip': no spec for Feix ids [7]")):
        (root / "template_specs.yaml").write_text(yaml.safe_dump(bad))
        with pytest.raises(ConfigError, match="template_specs.yaml") as err:
            hand_specs(load_hand(root))
        assert needle in str(err.value), (needle, str(err.value))


def test_a_hand_without_a_thumb_is_named_by_hands_check_and_templates_make(tmp_path):
    from dexfactory.scene.check import check_hand
    from dexfactory.synth.make_templates import hand_specs

    root = gripper(tmp_path, {"index": "f1", "middle": "f2", "thumb": "f3"})
    assert "needs a finger named thumb" in " ".join(check_hand(root).problems)
    with pytest.raises(ConfigError, match="needs a finger named 'thumb'"):
        hand_specs(load_hand(root))


# ---------------------------------------------------------------------------------------------- jobs


def test_a_jobs_manifest_names_its_hand_so_validate_works_from_anywhere(tmp_path, monkeypatch):
    from typer.testing import CliRunner

    from dexfactory.cli import app
    from dexfactory.data.shards import ShardStore
    from dexfactory.synth.config import load_config
    from dexfactory.synth.context import job_inputs
    from example_job import write_example_job

    root = copy_hand(tmp_path, "allegro")   # a copy named allegro: the name alone would find the shipped one
    shutil.copytree(template_dir("allegro"), root / "templates")
    job = write_example_job(tmp_path / "job")
    inputs = job_inputs(load_config(hand=str(root / "hand.yaml")), load_hand(root))
    assert inputs["hand"]["path"] == str((root / "hand.yaml").resolve()) and len(inputs["hand"]["sha256"]) == 64
    assert inputs["templates"]["dir"] == str((root / "templates").resolve())
    assert inputs["objects"] == str((tree("scenes") / "objects" / "household.yaml").resolve())
    store = ShardStore.open(job, {"example_job": "allegro", "objects": "household", "hand": "allegro"})
    store.update_state(inputs=inputs)

    elsewhere = tmp_path / "cwd"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    r = CliRunner().invoke(app, ["validate", str(job), "--sample", "1", "--replicas", "0"])
    assert r.exit_code == 0, r.output
    assert "/1 grasps pass" in r.output

    edit(root / "hand.yaml", "name: allegro", "name: allegro  # edited")
    r = CliRunner().invoke(app, ["validate", str(job), "--sample", "1", "--replicas", "0"])
    assert isinstance(r.exception, DataError) and "changed since the job ran" in str(r.exception)
    shutil.rmtree(root)
    r = CliRunner().invoke(app, ["validate", str(job), "--sample", "1", "--replicas", "0"])
    assert isinstance(r.exception, DataError) and "no longer exists" in str(r.exception)


def test_a_grasp_files_relative_hand_path_is_read_from_the_files_directory(tmp_path, monkeypatch):
    from typer.testing import CliRunner

    from dexfactory.cli import app
    from dexfactory.validate.grasp_files import load_grasp_file

    copy_hand(tmp_path, "allegro")
    examples = yaml.safe_load((tree("scenes") / "grasps" / "examples.yaml").read_text())
    entry = next(dict(e, hand="../allegro/hand.yaml") for e in examples["grasps"] if e["hand"] == "allegro")
    (tmp_path / "grasps").mkdir()
    path = tmp_path / "grasps" / "mine.yaml"
    path.write_text(yaml.safe_dump({"grasps": [entry]}))
    elsewhere = tmp_path / "cwd"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    assert load_grasp_file(path)[0].hand == str((tmp_path / "allegro" / "hand.yaml").resolve())
    r = CliRunner().invoke(app, ["validate", str(path), "--replicas", "0"])
    assert r.exit_code == 0, r.output
    assert "/1 grasps pass" in r.output


def test_a_round_whose_plan_repeats_the_last_one_is_skipped(tmp_path, monkeypatch):
    from dexfactory.data.shards import load_manifest
    from dexfactory.synth import pipeline
    from dexfactory.synth.config import load_config
    from dexfactory.synth.plan import Plan, repeats

    tpl = load_templates(load_hand("allegro"), [24])

    def plan(round_index, pose=0.0, n=2):
        return Plan(round=round_index, templates=tpl, object_index=np.zeros(n, int), template_index=np.zeros(n, int),
                    scale=np.ones(n), root_pos=np.full((n, 3), pose), root_quat=np.tile([1.0, 0, 0, 0], (n, 1)),
                    targets=np.zeros((n, 1, 3)), target_normals=np.zeros((n, 1, 3)), chunks=[np.arange(n)])

    assert repeats(plan(1), plan(0)) and repeats(plan(1, n=0), plan(0, n=0))
    assert not repeats(plan(1, pose=1e-6), plan(0)) and not repeats(plan(0), None)

    planned = []
    poses = {0: 0.0, 1: 0.5, 2: 0.5, 3: 0.7}   # round 2 repeats round 1
    monkeypatch.setattr(pipeline, "plan_or_resume",
                        lambda ctx, store, r, templates, align_only=None: planned.append(r) or plan(r, poses.get(r, 0.9)))
    # Without the type quota every round plans from all templates (with it, rounds > 0 align
    # only grown ones, and this job grows none).
    config = load_config(types="24", n=10, max_rounds=5, tactile=False, type_quota=False)
    summary = pipeline.run_job(config, tmp_path / "job", executor=lambda ctx, plan, requests: iter(()))
    assert planned == [0, 1, 2] and summary.complete
    rounds = load_manifest(tmp_path / "job")["state"]["rounds"]
    assert rounds["2"]["skipped"] == "its plan repeats round 1's" and "skipped" not in rounds["1"]


# ---------------------------------------------------------------------------------------------- scenes show


def test_scenes_show_takes_a_hand_yaml_and_frames_the_model_wherever_it_is(tmp_path):
    import mujoco
    from PIL import Image
    from typer.testing import CliRunner

    from dexfactory.cli import app
    from dexfactory.viz.render import model_framing

    root = copy_hand(tmp_path, "allegro")
    edit(root / "right_hand.xml", '<body name="palm" childclass="allegro">',
         '<body name="palm" childclass="allegro" pos="0.6 -0.4 0.3">')
    png = tmp_path / "far.png"
    r = CliRunner().invoke(app, ["scenes", "show", str(root / "hand.yaml"), "--out", str(png)])
    assert r.exit_code == 0, r.output
    img = np.asarray(Image.open(png).convert("L"))
    w = img.shape[1] // 3
    for k in range(3):   # the hand fills a good part of every view, not off-screen
        lit = img[:, k * w:(k + 1) * w] > 30
        assert lit.mean() > 0.03, (k, lit.mean())
        rows, cols = np.flatnonzero(lit.any(axis=1)), np.flatnonzero(lit.any(axis=0))
        assert rows[0] > 0 and rows[-1] < img.shape[0] - 1 and cols[0] > 0 and cols[-1] < w - 1   # whole hand inside

    spec = mujoco.MjSpec()
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.1, 0, 0], pos=[1.0, 2.0, 3.0])
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    lookat, distance = model_framing(model, data)
    assert lookat == pytest.approx([1.0, 2.0, 3.0])
    assert distance == pytest.approx(np.sqrt(3) * 0.1 / np.sin(np.radians(model.vis.global_.fovy) / 2))
