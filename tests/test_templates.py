"""Grasp templates: every shipped template loads and is consistent with its hand; bad ones are rejected."""

import shutil

import numpy as np
import pytest
import yaml

from dexfactory import taxonomy
from dexfactory.errors import ConfigError
from dexfactory.scene.hands import load_hand
from dexfactory.synth.templates import (HandGeometry, load_templates, read_template, save_template,
                                        template_arrays, template_dir, template_id)

HOUSEHOLD_IDS = {3, 16, 24, 14, 11, 1, 2, 15, 17}


@pytest.fixture(scope="module", params=["allegro", "leap"])
def hand(request):
    return load_hand(request.param)


def test_all_templates_load_and_cover_the_taxonomy(hand):
    templates = load_templates(hand)
    ids = {t.feix_id for t in templates}
    assert len(ids) >= 12
    assert {taxonomy.grasp_type(i).category for i in ids} == {"power", "intermediate", "precision"}
    assert HOUSEHOLD_IDS <= ids
    assert ids & {9, 30}
    for t in templates:
        assert t.hand == hand.name and t.generation == 0
        assert set(t.required_groups) <= set(hand.contact_groups())
        if t.feix_id in (3, 9, 11, 14, 16, 24):  # opposition grasps of the household set
            assert "thumb" in t.required_groups, t.slug
        assert len(t.required_groups) >= 2, t.slug
    assert len({template_id(t) for t in templates}) == len(templates)


def test_contacts_sit_on_the_collider_surface_with_inward_normals(hand):
    geo = HandGeometry(hand)
    for t in load_templates(hand):
        geo.set_q(np.asarray(t.q))
        p, n = t.contact_arrays()
        for (point, normal), c in zip(zip(p, n), t.contacts):
            assert abs(geo.body_distance(c.body, point[None])[0]) <= 3e-3
            # a step along the normal (into the object) leaves the hand collider
            assert geo.body_distance(c.body, (point + 2e-3 * normal)[None])[0] > 0.0
        np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-6)


def test_type_filter(hand):
    pinch = load_templates(hand, types=[24])
    assert [t.feix_id for t in pinch] == [24]
    power = load_templates(hand, types="power")
    assert power and all(t.grasp_type.category == "power" for t in power)


def _broken(tmp_path, hand, edit):
    src = template_dir(hand.name) / "24_tip_pinch.yaml"
    shutil.copy(src, tmp_path / src.name)
    data = yaml.safe_load(src.read_text())
    edit(data)
    (tmp_path / src.name).write_text(yaml.safe_dump(data))
    return tmp_path


@pytest.mark.parametrize("edit, field", [
    (lambda d: d["contacts"][0].update(body="no_such_body"), "contacts.0.body"),
    (lambda d: d["contacts"][0].update(point=[p + 0.01 * n for p, n in zip(d["contacts"][0]["point"],
                                                                            d["contacts"][0]["normal"])]),
     "contacts.0.point"),
    (lambda d: d["q"].__setitem__(1, 10.0), "q.1"),
    (lambda d: d.update(feix_id=99), "feix_id"),
    (lambda d: d.update(name="Power Sphere"), "name"),
    (lambda d: d.update(required_groups=["pinky"]), "required_groups"),
    (lambda d: d.update(q=d["q"][:-1]), "'q'"),
    (lambda d: d.update(hand="shadow"), "hand"),
    (lambda d: d["contacts"][0].update(normal=[0, 0, 0]), "contacts.0.normal"),
    # a reference sphere three times the size swallows the fingertips it was pinched between
    (lambda d: d["reference_object"].update(size=[3 * d["reference_object"]["size"][0]]), "reference_object"),
])
def test_rejects_bad_templates(tmp_path, edit, field):
    hand = load_hand("allegro")
    directory = _broken(tmp_path, hand, edit)
    with pytest.raises(ConfigError) as err:
        load_templates(hand, directory=directory)
    assert "24_tip_pinch.yaml" in str(err.value) and field in str(err.value)


def test_save_is_atomic_round_trip(tmp_path):
    hand = load_hand("allegro")
    tpl = load_templates(hand, types=[3])[0]
    grown = tpl.model_copy(update={"generation": 1})
    path = save_template(grown, hand, directory=tmp_path)
    assert path.name.startswith("03_medium_wrap_g1_") and not list(tmp_path.glob(".*.tmp"))
    back = read_template(path)
    assert template_id(back) == template_id(grown)
    np.testing.assert_allclose(back.q, grown.q, atol=1e-6)
    assert [t.generation for t in load_templates(hand, directory=tmp_path)] == [1]
    assert load_templates(hand, directory=tmp_path, generations=0) == []


def test_template_arrays_pad_contacts(hand):
    templates = load_templates(hand, types=[24, 3])
    arr = template_arrays(hand, templates)
    K = max(len(t.contacts) for t in templates)
    assert arr.contacts.shape == (2, K, 3) and arr.mask.sum() == sum(len(t.contacts) for t in templates)
    assert arr.collider_points.shape[0] == 2 and arr.collider_points.shape[1] > 100
    np.testing.assert_allclose(arr.approach, [[0, 0, 1]] * 2, atol=1e-9)


# Types whose shipped templates the generator reproduces on every machine tried; several others
# drift by a few mm in one contact (the patch-centre choice is sensitive), see docs/architecture.md.
REPRODUCED = {"allegro": [11, 24], "leap": [14], "shadow": [3, 24]}  # shadow: all 21 on the machine that made them


@pytest.mark.parametrize("hand_name", sorted(REPRODUCED))
def test_regenerating_shipped_templates_reproduces_them(tmp_path, hand_name):
    from dexfactory.synth.make_templates import check_templates

    report = check_templates(hand_name, tmp_path, REPRODUCED[hand_name])
    assert len(report) == len(REPRODUCED[hand_name])
    assert report == {name: [] for name in report}, report


def test_compare_templates_names_what_moved():
    from dexfactory.synth.make_templates import compare_templates

    tpl = load_templates(load_hand("allegro"), types=[24])[0]
    moved = tpl.model_copy(update={"contacts": [c.model_copy(update={"point": tuple(x + 1e-3 for x in c.point)})
                                                if i == 1 else c for i, c in enumerate(tpl.contacts)]})
    assert compare_templates(tpl, tpl) == []
    diffs = compare_templates(moved, tpl)
    assert len(diffs) == 1 and "contacts.1" in diffs[0] and "point" in diffs[0]


def test_a_contact_moved_within_its_patch_is_named_a_tie():
    """templates check says when a difference is only a contact sliding along the reference primitive
    (another sample of its contact patch), and not when the point leaves it or q moved."""
    from dexfactory.synth.make_templates import patch_tie

    tpl = load_templates(load_hand("leap"), types=[9])[0]   # a box pinched between two pads
    c = tpl.contacts[0]
    tangent = np.cross(c.normal, [0.0, 0.0, 1.0] if abs(c.normal[2]) < 0.9 else [1.0, 0.0, 0.0])
    tangent /= np.linalg.norm(tangent)

    def moved(offset, q=tpl.q):
        point = tuple(np.asarray(c.point) + offset)
        return tpl.model_copy(update={"q": q, "contacts": [c.model_copy(update={"point": point})] + tpl.contacts[1:]})

    assert not patch_tie(tpl, tpl)
    assert patch_tie(tpl, moved(2e-3 * tangent))
    assert not patch_tie(tpl, moved(3e-3 * np.asarray(c.normal)))       # off the primitive
    assert not patch_tie(tpl, moved(2e-3 * tangent, [x + 1e-3 for x in tpl.q]))


def test_templates_make_command_writes_and_rejects_unknown_types(tmp_path):
    from typer.testing import CliRunner

    from dexfactory.synth.templates_cli import app

    runner = CliRunner()
    r = runner.invoke(app, ["make", "allegro", "--out", str(tmp_path), "--types", "24"])
    assert r.exit_code == 0, r.output
    assert [p.name for p in tmp_path.glob("*.yaml")] == ["24_tip_pinch.yaml"]
    r = runner.invoke(app, ["make", "allegro", "--out", str(tmp_path), "--types", "7"])
    assert r.exit_code == 2 and "7" in r.output


def test_allegro_handle_templates_fit_a_handle_and_resist_every_push():
    """The Allegro light tool's contacts fit on a hand-tool handle (the thumb landing 78 mm down
    it made a 144 mm span no household handle had), and the index-extension wrap opposes its
    distal links with proximal ones (resting against the palm edge, every contact pushed the
    handle toward the fingers: QP residual 0.65)."""
    from dexfactory.scene.frames import quat_to_mat
    from dexfactory.validate import metrics

    hand = load_hand("allegro")
    by_id = {t.feix_id: t for t in load_templates(hand, generations=0)}
    tool = by_id[5]
    axis = quat_to_mat(np.asarray(tool.reference_object.quat))[:, 2]
    along = (np.array([c.point for c in tool.contacts]) - tool.reference_object.pos) @ axis
    assert np.ptp(along) < 0.125  # the household marker's length; a knife or screwdriver handle's
    extension = by_id[17]
    points = np.array([c.point for c in extension.contacts])
    normals = np.array([c.normal for c in extension.contacts])
    assert np.max(metrics.qp_residual(points, normals, per_push=True)) < 0.05
    touching = {c.body for c in extension.contacts}
    assert {"mf_proximal", "rf_proximal"} <= touching
    assert not touching & {"ff_proximal", "ff_medial", "ff_distal"}  # the index stays extended
    # prismatic 2 finger: the pads pinch 2 cm; at 15 mm they also fit a mug handle's 12 mm grip
    # at the 1.2 scale bound with the thumb in the handle's gap, where stage 2 rejected every pose
    assert 2 * by_id[8].reference_object.size[2] > 1.2 * 0.012 + 0.003
