"""``dexfactory hands check``: each convention a broken copy of a hand breaks is named."""

from __future__ import annotations


import pytest

from dexfactory.errors import UnknownNameError
from dexfactory.scene.check import check_hand
from hand_copies import copy_hand, edit


def _one(lines: list[str], pattern: str) -> str:
    import re

    hits = [line for line in lines if re.search(pattern, line)]
    assert len(hits) == 1, f"{pattern!r} in {lines}"
    return hits[0]


@pytest.mark.parametrize("name", ["shadow", "allegro", "leap"])
def test_the_shipped_hands_pass(name):
    report = check_hand(name)
    assert report.ok, report.problems
    assert not report.warnings
    if name == "shadow":
        assert sum("modelled" in n for n in report.notes) == 4


def test_every_problem_of_a_broken_copy_is_named_at_once(tmp_path):
    root = copy_hand(tmp_path)
    xml = root / "right_hand.xml"
    # the index tip site on the capsule's axis (its end cap), the middle one floating 1 cm off the pad
    edit(xml, '<site name="index_tip" pos="0 -0.0085 0.016"/>', '<site name="index_tip" pos="0 0 0.0265"/>')
    edit(xml, '<site name="middle_tip" pos="0 -0.0085 0.016"/>', '<site name="middle_tip" pos="0 -0.0185 0.016"/>')
    # a cylinder collider, and a contact body without any collider
    edit(xml, '<geom name="ffproximal_col" class="col" type="capsule"', '<geom name="ffproximal_col" class="col" type="cylinder"')
    edit(xml, '<geom name="rfknuckle_col" class="col"', '<geom name="rfknuckle_col" class="vis"')
    report = check_hand(root)
    assert not report.ok
    assert "on the capsule's axis" in _one(report.problems, "fingers.index.tip_site")
    assert "+10.0 mm from the surface" in _one(report.problems, "fingers.middle.tip_site")
    assert "cylinder collider" in _one(report.problems, "ffproximal_col")
    assert "no collider in geom group 3" in _one(report.problems, "'rfknuckle'")
    assert len(report.problems) == 4


def test_a_missing_body_lists_the_bodies_the_mjcf_has(tmp_path):
    root = copy_hand(tmp_path)
    edit(root / "hand.yaml", "contact_bodies: [ffknuckle, ffproximal, ffmiddle, ffdistal]",
          "contact_bodies: [ffknuckle, ffproximal, ff_middle, ffdistal]")
    line = _one(check_hand(root).problems, "ff_middle")
    assert "fingers.index.contact_bodies" in line and "its bodies are: forearm, wrist, palm, ffknuckle" in line


def test_an_mjcf_that_compiles_to_an_empty_model_says_so(tmp_path):
    root = copy_hand(tmp_path)
    (root / "right_hand.xml").write_text('<mujoco model="empty"><worldbody/></mujoco>')
    report = check_hand(root)
    assert report.problems == [_one(report.problems, "compiles to an empty model")]


def test_palm_frame_off_the_palm_and_fingers_the_generator_needs(tmp_path):
    root = copy_hand(tmp_path)
    edit(root / "hand.yaml", "palm_frame: {pos: [0.047, -0.01, 0.011]", "palm_frame: {pos: [0.047, -0.01, 0.04]")
    edit(root / "hand.yaml", "  ring:\n", "  fourth:\n")   # plays the ring finger's part, by its place in hand.yaml
    edit(root / "hand.yaml", "{finger: ring,", "{finger: fourth,")
    edit(root / "hand.yaml", "  thumb:\n", "  opposing:\n")
    edit(root / "hand.yaml", "{finger: thumb,", "{finger: opposing,")
    report = check_hand(root)
    assert "+29.0 mm from the surface of the palm colliders" in _one(report.problems, "palm_frame.pos")
    assert "needs a finger named thumb" in _one(report.problems, "template generator")
    edit(root / "hand.yaml", "  opposing:\n", "  thumb:\n")
    edit(root / "hand.yaml", "{finger: opposing,", "{finger: thumb,")
    report = check_hand(root)
    assert not [p for p in report.problems if "template generator" in p]
    assert "fourth as the ring (fingers in hand.yaml order)" in _one(report.notes, "poses fourth")


def test_couplings_and_tendons_are_modelled_or_warned_never_dropped(tmp_path):
    root = copy_hand(tmp_path)
    xml = root / "right_hand.xml"
    edit(root / "hand.yaml", "  - {joint: LFJ1, follows: LFJ2}\n", "")
    edit(xml, "  <actuator>", '  <tendon><fixed name="th_sum"><joint joint="THJ2" coef="1"/>'
                              '<joint joint="THJ1" coef="1"/></fixed></tendon>\n  <actuator>')
    report = check_hand(root)
    assert "add {joint: LFJ1, follows: LFJ2" in _one(report.problems, "couples LFJ1 to LFJ2")
    assert "joints THJ2, THJ1" in _one(report.warnings, "tendon 'th_sum'")
    assert sum("modelled" in n for n in report.notes) == 3


def test_per_joint_mjcf_gains_that_one_kp_overwrites_are_warned(tmp_path):
    root = copy_hand(tmp_path, "allegro")
    edit(root / "right_hand.xml", '<position name="ffa1" joint="ffj1" class="proximal"/>',
          '<position name="ffa1" joint="ffj1" class="proximal" kp="12"/>')
    report = check_hand(root)
    assert report.ok
    assert "ffj1: 12" in _one(report.warnings, "actuator.kp")


def test_cli_exits_2_naming_each_problem(tmp_path):
    from typer.testing import CliRunner

    from dexfactory.cli import app
    from dexfactory.scene.cli import app as hands_app

    root = copy_hand(tmp_path)
    edit(root / "right_hand.xml", '<site name="thumb_tip" pos="0 -0.0095 0.016"/>', "")
    if not any(g.name == "hands" for g in app.registered_groups):
        app.add_typer(hands_app, name="hands")
    r = CliRunner().invoke(app, ["hands", "check", str(root)])
    assert r.exit_code == 2
    assert "site 'thumb_tip' is not in the MJCF" in r.output and "1 problem(s)" in r.output
    assert "Traceback" not in r.output
    r = CliRunner().invoke(app, ["hands", "check", "shadow"])
    assert r.exit_code == 0 and "ok" in r.output
    with pytest.raises(UnknownNameError, match="neither a shipped hand"):
        check_hand(str(tmp_path / "nowhere"))
