"""Hand library: the shipped Allegro and LEAP models, hand.yaml checks, and their physics."""

from __future__ import annotations

import math
import pickle
import shutil
import sys

import mujoco
import numpy as np
import pytest

from dexfactory.errors import AssetError, ConfigError, DataError, UnknownNameError
from dexfactory.resources import tree
from dexfactory.scene.hands import Hand, list_hands, load_hand
from hand_copies import copy_hand, edit

HANDS = ("allegro", "leap")
NON_THUMB = ("index", "middle", "ring")
PROTOCOL_DT = 0.004  # validation protocol timestep (DESIGN.md)

# Published kinematics (see the MJCF headers): root origin -> middle-finger distal joint when straight.
# Allegro: knuckle offset 0.0007 + link lengths 0.0164 + 0.054 + 0.0384, along +x.
ALLEGRO_MIDDLE_DISTAL_JOINT = np.array([0.0007 + 0.0164 + 0.054 + 0.0384, 0.0, 0.0])
# LEAP: URDF chain palm_lower -> mcp_joint -> pip -> dip -> fingertip, in this file's root frame.
LEAP_INDEX_DISTAL_JOINT = np.array([0.0822, -0.0226, 0.0195])


@pytest.fixture(scope="module", params=HANDS)
def hand(request) -> Hand:
    return load_hand(request.param)


def _straight(hand: Hand) -> np.ndarray:
    return np.clip(np.zeros(hand.dof), hand.lower, hand.upper)


def _kinematics(hand: Hand, q: np.ndarray) -> tuple[mujoco.MjModel, mujoco.MjData]:
    model = hand.model()
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    return model, data


def _in_palm_frame(hand: Hand, points: np.ndarray) -> np.ndarray:
    """Root-frame points (the root body sits at the world origin) -> palm-frame coordinates."""
    pos = np.array(hand.config.palm_frame.pos)
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, np.array(hand.config.palm_frame.quat, dtype=float))
    return (np.asarray(points) - pos) @ rot.reshape(3, 3)


def _tip(hand: Hand, data: mujoco.MjData, model: mujoco.MjModel, finger: str) -> np.ndarray:
    return data.site_xpos[model.site(hand.config.fingers[finger].tip_site).id].copy()


# ----------------------------------------------------------------------------- the shipped hands


def test_list_hands_has_both():
    assert set(HANDS) <= set(list_hands())


def test_loads_and_compiles_with_16_dof(hand):
    model = hand.model()
    assert hand.dof == 16 == model.nq == model.nu == len(hand.joint_names)
    assert set(hand.config.fingers) == {"index", "middle", "ring", "thumb"}
    root = model.body(hand.config.root_body)
    assert root.parentid[0] == 0 and root.jntnum[0] == 0  # no joint: the assembly makes it mocap
    assert isinstance(hand.spec(), mujoco.MjSpec) and hand.spec() is not hand.spec()


def test_yaml_limits_match_mjcf(hand):
    model = hand.model()
    for i, name in enumerate(hand.joint_names):
        np.testing.assert_allclose(model.joint(name).range, [hand.lower[i], hand.upper[i]], atol=1e-9)
        assert model.joint(name).qposadr[0] == i  # hand.yaml order == qpos order


def test_safe_limits_are_five_degrees_inside(hand):
    margin = math.radians(5.0)
    np.testing.assert_allclose(hand.safe_lower - hand.lower, margin, rtol=0, atol=1e-12)
    np.testing.assert_allclose(hand.upper - hand.safe_upper, margin, rtol=0, atol=1e-12)
    assert np.all(hand.safe_lower < hand.safe_upper)


def test_actuators_follow_joint_order_with_configured_gains(hand):
    model = hand.model()
    kp, force = hand.config.actuator.kp, hand.config.actuator.forcerange
    assert kp == 5.0 and force == 3.0
    for a, name in enumerate(hand.joint_names):
        assert model.joint(model.actuator_trnid[a, 0]).name == name
    np.testing.assert_allclose(model.actuator_gainprm[:, 0], kp)
    np.testing.assert_allclose(model.actuator_biasprm[:, 1], -kp)
    np.testing.assert_allclose(model.actuator_forcerange, np.tile([-force, force], (16, 1)))
    np.testing.assert_allclose(model.actuator_ctrlrange, np.c_[hand.lower, hand.upper], atol=1e-9)


def test_actuator_gain_comes_from_hand_yaml(tmp_path):
    root = copy_hand(tmp_path, "allegro")
    edit(root / "hand.yaml", "actuator: {kp: 5.0", "actuator: {kp: 2.5")
    model = load_hand(root).model()
    np.testing.assert_allclose(model.actuator_gainprm[:, 0], 2.5)


def test_geoms_follow_the_mjx_conventions(hand):
    model = hand.model()
    box, capsule = int(mujoco.mjtGeom.mjGEOM_BOX), int(mujoco.mjtGeom.mjGEOM_CAPSULE)
    colliders = [g for g in range(model.ngeom) if model.geom_group[g] == 3]
    visuals = [g for g in range(model.ngeom) if model.geom_group[g] == 1]
    assert colliders and visuals and len(colliders) + len(visuals) == model.ngeom
    assert all(int(model.geom_type[g]) in (box, capsule) for g in colliders)
    assert np.all(model.geom_contype == 0) and np.all(model.geom_conaffinity == 0)
    for spec_geom in hand.spec().geoms:
        if spec_geom.group == 1:
            assert spec_geom.density == 0
    # every fingertip site's distal body carries a capsule (smooth contact)
    for finger in hand.config.fingers.values():
        body = model.site(finger.tip_site).bodyid[0]
        assert any(int(model.geom_type[g]) == capsule for g in colliders if model.geom_bodyid[g] == body)
    total = model.body_subtreemass[model.body(hand.config.root_body).id]
    assert 0.6 < total < 1.1  # Allegro ~0.95 kg, LEAP ~0.75 kg (URDF masses)


def test_fingers_close_toward_palm_plus_z(hand):
    model, data = _kinematics(hand, _straight(hand))
    open_tips = {f: _in_palm_frame(hand, _tip(hand, data, model, f)) for f in NON_THUMB}
    model, data = _kinematics(hand, 0.8 * hand.upper)
    for finger in NON_THUMB:
        closed = _in_palm_frame(hand, _tip(hand, data, model, finger))
        assert closed[2] > open_tips[finger][2] + 0.005, finger
        assert closed[0] < open_tips[finger][0] - 0.05, finger  # and curls back toward the wrist


def test_thumb_opposes_out_of_the_palm(hand):
    q = _straight(hand)
    thumb = [hand.joint_names.index(j) for j in hand.config.fingers["thumb"].joints]
    q[thumb[0]] = hand.safe_upper[thumb[0]] * 0.9 + hand.safe_lower[thumb[0]] * 0.1
    model, data = _kinematics(hand, q)
    tip = _in_palm_frame(hand, _tip(hand, data, model, "thumb"))
    assert tip[2] > 0.05  # thumb tip well above the palm face, ready to oppose the fingers


def test_straight_finger_geometry_matches_published_kinematics():
    allegro = load_hand("allegro")
    model, data = _kinematics(allegro, _straight(allegro))
    np.testing.assert_allclose(data.xpos[model.body("mf_distal").id], ALLEGRO_MIDDLE_DISTAL_JOINT, atol=1e-6)
    # Allegro V4: knuckle-to-fingertip ~0.15 m; the pad centre sits a little short of the tip end.
    assert 0.125 < np.linalg.norm(_tip(allegro, data, model, "middle")) < 0.155
    for finger in ("index", "ring"):  # 0.0435 m finger spacing
        assert abs(abs(_tip(allegro, data, model, finger)[1]) - 0.055) < 0.005

    leap = load_hand("leap")
    model, data = _kinematics(leap, _straight(leap))
    np.testing.assert_allclose(data.xpos[model.body("if_ds").id], LEAP_INDEX_DISTAL_JOINT, atol=2e-4)
    assert 0.10 < np.linalg.norm(_tip(leap, data, model, "index")) < 0.14
    spacing = _tip(leap, data, model, "middle")[1] - _tip(leap, data, model, "index")[1]
    assert abs(spacing - 0.0454) < 0.002  # LEAP finger spacing 45.4 mm


def test_tactile_pads_lie_on_the_fingertip_pad_facing_out(hand):
    assert [p.finger for p in hand.tactile_sensors] == ["thumb", "index", "middle"]
    model, data = _kinematics(hand, _straight(hand))
    for pad in hand.tactile_sensors:
        assert pad.thickness == 0.003 and 0.01 <= min(pad.size) <= max(pad.size) <= 0.03
        body = model.body(pad.body).id
        assert pad.body in hand.config.fingers[pad.finger].contact_bodies
        rot = data.xmat[body].reshape(3, 3)
        origin = data.xpos[body] + rot @ np.array(pad.pos)
        pad_rot = np.zeros(9)
        mujoco.mju_quat2Mat(pad_rot, np.array(pad.quat))
        normal = rot @ pad_rot.reshape(3, 3)[:, 2]
        # on the fingertip capsule's surface: distance to its axis == its radius
        caps = [g for g in range(model.ngeom) if model.geom_bodyid[g] == body and model.geom_group[g] == 3
                and int(model.geom_type[g]) == int(mujoco.mjtGeom.mjGEOM_CAPSULE)]
        g = caps[0]
        axis = data.geom_xmat[g].reshape(3, 3)[:, 2]
        rel = origin - data.geom_xpos[g]
        radial = rel - axis * (rel @ axis)
        assert abs(np.linalg.norm(radial) - model.geom_size[g, 0]) < 1e-4
        np.testing.assert_allclose(radial / np.linalg.norm(radial), normal, atol=1e-3)  # +z outward
        if pad.finger != "thumb":
            assert _in_palm_frame(hand, origin + normal)[2] - _in_palm_frame(hand, origin)[2] > 0.99


def test_contact_groups(hand):
    groups = hand.contact_groups()
    assert set(groups) == {"index", "middle", "ring", "thumb", "palm"}
    assert groups["palm"] == ["palm"]
    model = hand.model()
    for bodies in groups.values():
        for body in bodies:
            assert model.body(body).id >= 0


def test_normalize_round_trip_and_limits(hand):
    np.testing.assert_allclose(hand.normalize(hand.norm_lower), -1.0)
    np.testing.assert_allclose(hand.normalize(hand.norm_upper), 1.0)
    q = np.random.default_rng(0).uniform(hand.lower, hand.upper, size=(5, 7, hand.dof))
    x = hand.normalize(q)
    assert x.shape == q.shape and np.all(np.abs(x) <= 1.0)
    np.testing.assert_allclose(hand.denormalize(x), q, atol=1e-12)
    with pytest.raises(DataError, match="last axis"):
        hand.normalize(np.zeros(hand.dof + 1))


def test_hand_pickles_for_worker_processes(hand):
    clone = pickle.loads(pickle.dumps(hand))
    assert clone.joint_names == hand.joint_names and clone.model().nu == 16
    np.testing.assert_array_equal(clone.safe_upper, hand.safe_upper)


def test_arrays_are_read_only(hand):
    with pytest.raises(ValueError):
        hand.lower[0] = 0.0


# ----------------------------------------------------------------------------- physics


def _protocol_model(hand: Hand) -> mujoco.MjModel:
    model = hand.model()
    model.opt.timestep = PROTOCOL_DT
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    return model


def test_passive_ten_seconds_is_stable(hand):
    model = _protocol_model(hand)
    data = mujoco.MjData(model)
    data.qpos[:] = np.random.default_rng(1).uniform(hand.safe_lower, hand.safe_upper)
    data.ctrl[:] = 0.0  # clamped into ctrlrange by MuJoCo
    margin = math.radians(hand.config.safety_margin_deg)
    worst = -np.inf
    for _ in range(int(10.0 / PROTOCOL_DT)):
        mujoco.mj_step(model, data)
        worst = max(worst, np.max(np.maximum(hand.lower - data.qpos, data.qpos - hand.upper)))
    assert np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))
    assert worst < margin
    assert np.abs(data.qvel).max() < 1e-2  # settled


def test_position_control_reaches_target_in_one_second(hand):
    model = _protocol_model(hand)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(2)
    for _ in range(2):
        mujoco.mj_resetData(model, data)
        data.qpos[:] = 0.5 * (hand.lower + hand.upper)
        target = rng.uniform(hand.safe_lower, hand.safe_upper)
        data.ctrl[:] = target
        for _ in range(int(1.0 / PROTOCOL_DT)):
            mujoco.mj_step(model, data)
        assert np.abs(data.qpos - target).max() < 0.05


# ----------------------------------------------------------------------------- bad input


def test_loads_from_a_directory_or_yaml_path(tmp_path):
    root = copy_hand(tmp_path, "leap")
    assert load_hand(root).dof == 16
    assert load_hand(root / "hand.yaml").root == root.resolve()


def test_bad_yaml_syntax(tmp_path):
    root = copy_hand(tmp_path, "allegro")
    (root / "hand.yaml").write_text("name: allegro\njoints: [ {name: x\n")
    with pytest.raises(ConfigError, match="hand.yaml.*not valid YAML"):
        load_hand(root)


def test_missing_field(tmp_path):
    root = copy_hand(tmp_path, "allegro")
    edit(root / "hand.yaml", "actuator: {kp: 5.0, kv: 0.0, forcerange: 3.0}", "")
    with pytest.raises(ConfigError, match=r"hand.yaml: field 'actuator'"):
        load_hand(root)


def test_limit_with_lower_above_upper(tmp_path):
    root = copy_hand(tmp_path, "allegro")
    edit(root / "hand.yaml", "{name: ffj1, lower: -0.196, upper: 1.61}", "{name: ffj1, lower: 1.7, upper: 1.61}")
    with pytest.raises(ConfigError, match=r"hand.yaml: field 'joints.1'.*lower"):
        load_hand(root)


def test_limit_disagreeing_with_mjcf(tmp_path):
    root = copy_hand(tmp_path, "allegro")
    edit(root / "hand.yaml", "{name: ffj1, lower: -0.196, upper: 1.61}", "{name: ffj1, lower: -0.196, upper: 1.5}")
    with pytest.raises(ConfigError, match=r"hand.yaml: field 'joints.1' \(ffj1\).*disagree"):
        load_hand(root)


def test_contact_body_not_in_mjcf(tmp_path):
    root = copy_hand(tmp_path, "leap")
    edit(root / "hand.yaml", "contact_bodies: [if_bs, if_px, if_md, if_ds]", "contact_bodies: [if_bs, if_px, if_md, nope]")
    with pytest.raises(AssetError, match=r"hand.yaml: field 'fingers.index.contact_bodies'.*'nope'"):
        load_hand(root)


def test_tip_site_not_in_mjcf(tmp_path):
    root = copy_hand(tmp_path, "leap")
    edit(root / "hand.yaml", "tip_site: ring_tip", "tip_site: ring_pad")
    with pytest.raises(AssetError, match=r"fingers.ring.tip_site"):
        load_hand(root)


def test_joint_missing_from_mjcf_or_yaml(tmp_path):
    root = copy_hand(tmp_path, "allegro")
    edit(root / "hand.yaml", "{name: thj3,", "{name: thj9,")
    edit(root / "hand.yaml", "joints: [thj0, thj1, thj2, thj3]", "joints: [thj0, thj1, thj2, thj9]")
    with pytest.raises(AssetError, match=r"\['thj9'\] are not joints of the MJCF"):
        load_hand(root)
    root = copy_hand(tmp_path / "b", "allegro")
    edit(root / "hand.yaml", "  - {name: thj3, lower: -0.162, upper: 1.719}\n", "")
    edit(root / "hand.yaml", "joints: [thj0, thj1, thj2, thj3]", "joints: [thj0, thj1, thj2]")
    edit(root / "hand.yaml", "-0.189, -0.162]", "-0.189]")
    edit(root / "hand.yaml", "1.644, 1.719]", "1.644]")
    with pytest.raises(AssetError, match=r"MJCF joints \['thj3'\] are missing from hand.yaml"):
        load_hand(root)


def test_actuator_order_must_match_joints(tmp_path):
    root = copy_hand(tmp_path, "allegro")
    xml = root / "right_hand.xml"
    edit(xml, 'joint="ffj0" class="base"', 'joint="TMP"')
    edit(xml, 'joint="ffj1" class="proximal"', 'joint="ffj0" class="base"')
    edit(xml, 'joint="TMP"', 'joint="ffj1" class="proximal"')
    with pytest.raises(AssetError, match=r"actuator 0 .* drives 'ffj1', expected 'ffj0'"):
        load_hand(root)


def test_mjcf_missing_or_broken(tmp_path):
    root = copy_hand(tmp_path, "allegro")
    (root / "right_hand.xml").unlink()
    with pytest.raises(AssetError, match=r"hand.yaml: field 'mjcf'.*does not exist"):
        load_hand(root)
    (root / "right_hand.xml").write_text("<mujoco><worldbody><body name='palm'><geom type='box'/></body></mujoco>")
    with pytest.raises(AssetError, match=r"does not load or compile"):
        load_hand(root)


def test_unknown_hand_name_lists_known_hands():
    with pytest.raises(UnknownNameError, match=r"unknown hand 'shadowy'.*allegro, leap"):
        load_hand("shadowy")


# ----------------------------------------------------------------------------- menagerie source


def test_menagerie_without_local_assets_raises(tmp_path, monkeypatch):
    pytest.importorskip("mujoco_menagerie")
    monkeypatch.delenv("MENAGERIE_ROOT", raising=False)
    monkeypatch.setenv("MENAGERIE_CACHE_DIR", str(tmp_path / "empty-cache"))
    with pytest.raises(AssetError, match=r"not on this machine.*MENAGERIE_ROOT"):
        load_hand("menagerie:wonik_allegro")
    monkeypatch.setenv("MENAGERIE_ROOT", str(tmp_path / "no-checkout"))
    with pytest.raises(AssetError, match=r"MENAGERIE_ROOT"):
        load_hand("menagerie:leap_hand")


def test_menagerie_from_a_local_root(tmp_path, monkeypatch):
    """A local MENAGERIE_ROOT is read without any download; joints and limits come from the model."""
    pytest.importorskip("mujoco_menagerie")
    checkout = tmp_path / "menagerie" / "wonik_allegro"
    checkout.mkdir(parents=True)
    # Stand-in for the real directory (no meshes here): our primitive model under Menagerie's file name.
    shutil.copy(tree("scenes") / "hands" / "allegro" / "right_hand.xml", checkout / "right_hand.xml")
    monkeypatch.setenv("MENAGERIE_ROOT", str(tmp_path / "menagerie"))
    hand = load_hand("menagerie:wonik_allegro")
    assert hand.dof == 16 and hand.joint_names[0] == "ffj0" and hand.config.fingers == {}
    np.testing.assert_allclose(hand.upper[:2], [0.47, 1.61])
    assert hand.model().nu == 16
    with pytest.raises(UnknownNameError, match="not a Menagerie robot"):
        load_hand("menagerie:no_such_robot")


def test_menagerie_without_the_package_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco_menagerie", None)  # makes `import mujoco_menagerie` fail
    with pytest.raises(AssetError, match=r"pip install 'dexfactory\[menagerie\]'"):
        load_hand("menagerie:wonik_allegro")
