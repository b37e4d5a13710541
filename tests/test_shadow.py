"""The Shadow hand: 24 joints, coupled distal joints, a held wrist, five fingers, its templates."""

from __future__ import annotations


import mujoco
import numpy as np
import pytest

from dexfactory.errors import AssetError, ConfigError
from dexfactory.resources import tree
from dexfactory.scene.hands import load_hand
from hand_copies import copy_hand, edit

PROTOCOL_DT = 0.004
FINGERS = ("index", "middle", "ring", "little")
# Published Shadow kinematics: knuckle -> middle joint 45 mm, middle -> distal joint 25 mm.
PROXIMAL, MIDDLE = 0.045, 0.025


@pytest.fixture(scope="module")
def shadow():
    return load_hand("shadow")


def _index(hand, name: str) -> int:
    return hand.joint_names.index(name)


def test_loads_with_24_joints_five_fingers_and_a_record_of_all_of_them(shadow):
    model = shadow.model()
    assert shadow.dof == 24 == model.nq == model.nu
    assert shadow.joint_names[:2] == ("WRJ2", "WRJ1")
    assert set(shadow.fingers) == {"index", "middle", "ring", "little", "thumb"}
    assert len(shadow.config.fingers["little"].joints) == 5 and len(shadow.config.fingers["thumb"].joints) == 5
    names = [model.equality(e).name for e in range(model.neq)]
    assert names == ["couple_FF", "couple_MF", "couple_RF", "couple_LF", "hold_WRJ2", "hold_WRJ1"]
    # the free joints are all but the four distal joints and the two wrist joints
    assert len(shadow.free_joints) == 18
    assert shadow.normalize(shadow.norm_upper).shape == (24,)


def test_link_lengths_follow_the_published_kinematics(shadow):
    model = shadow.model()
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    for p in ("ff", "mf", "rf", "lf"):
        j3, j2, j1 = (data.xanchor[model.joint(f"{p.upper()}J{k}").id] for k in (3, 2, 1))
        assert np.linalg.norm(j2 - j3) == pytest.approx(PROXIMAL, abs=1e-9)
        assert np.linalg.norm(j1 - j2) == pytest.approx(MIDDLE, abs=1e-9)
        # straight fingers point along the root frame's +x
        np.testing.assert_allclose((j1 - j3) / np.linalg.norm(j1 - j3), [1, 0, 0], atol=1e-6)


def test_fingers_close_toward_palm_plus_z_and_index_is_on_minus_y(shadow):
    model = shadow.model()
    data = mujoco.MjData(model)
    tip = {f: model.site(shadow.config.fingers[f].tip_site).id for f in FINGERS}
    mujoco.mj_kinematics(model, data)
    open_tips = {f: data.site_xpos[tip[f]].copy() for f in FINGERS}
    assert open_tips["index"][1] < open_tips["middle"][1] < open_tips["ring"][1] < open_tips["little"][1]
    data.qpos[:] = shadow.constrain(np.clip(0.8 * shadow.upper, shadow.lower, shadow.upper))
    mujoco.mj_kinematics(model, data)
    for f in FINGERS:
        assert data.site_xpos[tip[f]][2] > open_tips[f][2] + 0.02, f


def test_per_joint_gains_keep_the_stiffer_wrist(shadow):
    model = shadow.model()
    kp = model.actuator_gainprm[:, 0]
    assert kp[0] == kp[1] == 20.0 and np.all(kp[2:] == 5.0)
    np.testing.assert_allclose(model.actuator_forcerange[0], [-10, 10])
    np.testing.assert_allclose(model.actuator_forcerange[2], [-3, 3])


def test_constrain_couples_distal_joints_and_holds_the_wrist(shadow):
    q = np.clip(np.random.default_rng(0).uniform(shadow.lower, shadow.upper, (3, 24)), shadow.lower, shadow.upper)
    c = shadow.constrain(q)
    for p in ("FF", "MF", "RF", "LF"):
        np.testing.assert_array_equal(c[:, _index(shadow, f"{p}J1")], q[:, _index(shadow, f"{p}J2")])
    assert np.all(c[:, :2] == 0.0)
    np.testing.assert_array_equal(np.delete(c, [0, 1, 5, 9, 13, 18], axis=1), np.delete(q, [0, 1, 5, 9, 13, 18], axis=1))


def test_free_joint_map_is_constrain_as_an_affine_map(shadow):
    """q = E q[free] + offset reproduces constrain inside the limits: the RL environment's actions
    move the 18 free joints and this map gives the 24 targets."""
    E, offset = shadow.free_joint_map()
    free = list(shadow.free_joints)
    assert E.shape == (24, 18) and np.count_nonzero(E) == 22  # 18 free joints + 4 coupled J1
    q = np.random.default_rng(2).uniform(shadow.lower, shadow.upper, (5, 24))
    np.testing.assert_array_equal(q[:, free] @ E.T + offset, shadow.constrain(q))
    from dataclasses import replace

    from dexfactory.scene.hands import HeldJoint

    held = replace(shadow, config=shadow.config.model_copy(update={"held_joints": [HeldJoint(name="WRJ1", value=0.1)]}))
    E1, offset1 = held.free_joint_map()  # a held joint is its value, whatever the free joints do
    assert E1.shape == (24, 19) and offset1[_index(shadow, "WRJ1")] == 0.1 and not E1[_index(shadow, "WRJ1")].any()
    allegro = load_hand("allegro")
    E, offset = allegro.free_joint_map()
    np.testing.assert_array_equal(E, np.eye(allegro.dof))
    assert not offset.any()


def test_physics_couples_j1_to_j2_and_holds_the_wrist(shadow):
    model = shadow.model()
    model.opt.timestep = PROTOCOL_DT
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    data = mujoco.MjData(model)
    target = shadow.constrain(np.random.default_rng(1).uniform(shadow.safe_lower, shadow.safe_upper))
    data.ctrl[:] = target
    data.ctrl[:2] = [0.1, -0.3]   # commands the wrist away: the hold wins over its servo
    for _ in range(int(1.0 / PROTOCOL_DT)):
        mujoco.mj_step(model, data)
    assert np.all(np.isfinite(data.qpos))
    assert np.abs(data.qpos[:2]).max() < 0.02
    for p in ("FF", "MF", "RF", "LF"):
        assert abs(data.qpos[_index(shadow, f"{p}J1")] - data.qpos[_index(shadow, f"{p}J2")]) < 0.01
    free = list(shadow.free_joints)
    assert np.abs(data.qpos[free] - target[free]).max() < 0.05


def test_templates_load_with_coupled_q_and_the_little_finger_wrapping(shadow):
    from dexfactory.synth.templates import load_templates

    templates = load_templates(shadow)
    assert len(templates) == 21   # the 18 shared types and the Shadow's 7, 26, 28
    for t in templates:
        q = np.asarray(t.q)
        np.testing.assert_allclose(q, shadow.constrain(q), atol=1e-6, err_msg=t.slug)
    power = {t.feix_id: t for t in templates}
    for fid in (1, 3, 11):
        assert {"index", "middle", "ring", "little", "thumb", "palm"} <= set(power[fid].required_groups)
    assert power[24].required_groups == ["index", "thumb"]


def test_five_finger_types_touch_with_the_fingers_feix_names(shadow):
    """Types 7, 26 and 28 (Feix VF2 2-4, 2-4, 2-3) exist on the Shadow only because its little
    finger makes them differ from the 2-5 types: the fingers outside VF2 must stay off the object,
    and the pad-opposition spheres (26, 28) off the palm; type 13 is on all five distal pads."""
    from dexfactory.synth.templates import load_templates

    by_id = {t.feix_id: t for t in load_templates(shadow, "7,8,13,26,28")}
    assert by_id[7].required_groups == ["index", "middle", "ring", "thumb"]
    assert by_id[8].required_groups == ["index", "middle", "thumb"]
    assert by_id[26].required_groups == ["index", "middle", "ring", "thumb"]
    assert by_id[28].required_groups == ["index", "middle", "thumb"]
    distal = {c.body for c in by_id[13].contacts if c.body.endswith("distal")}
    assert distal == {"ffdistal", "mfdistal", "rfdistal", "lfdistal", "thdistal"}


def test_tactile_pads_on_all_five_fingertips_face_out_of_the_pad(shadow):
    model = shadow.model()
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    assert [p.finger for p in shadow.tactile_sensors] == ["thumb", "index", "middle", "ring", "little"]
    for pad in shadow.tactile_sensors:
        body = model.body(pad.body).id
        rot = data.xmat[body].reshape(3, 3)
        pad_rot = np.zeros(9)
        mujoco.mju_quat2Mat(pad_rot, np.array(pad.quat))
        normal = rot @ pad_rot.reshape(3, 3)[:, 2]
        origin = data.xpos[body] + rot @ np.array(pad.pos)
        site = data.site_xpos[model.site(shadow.config.fingers[pad.finger].tip_site).id]
        assert np.linalg.norm(site - origin) < 0.005        # the pad is where the tip site is
        g = next(g for g in range(model.ngeom) if model.geom_bodyid[g] == body and model.geom_group[g] == 3)
        rel = origin - data.geom_xpos[g]
        axis = data.geom_xmat[g].reshape(3, 3)[:, 2]
        radial = rel - axis * (rel @ axis)
        np.testing.assert_allclose(radial / np.linalg.norm(radial), normal, atol=1e-6)


def test_retargeter_drives_five_fingers_with_coupling_and_held_wrist(shadow):
    from dexfactory.real.retarget import Retargeter
    from dexfactory.real.teleop import ScriptedOperator

    r = Retargeter(shadow)
    assert r.fingers == ("index", "middle", "ring", "little", "thumb")
    op = ScriptedOperator(noise_mm=1.0, skill=0.9, seed=0)
    r.calibrate(op.open_keypoints())
    frames, _ = op.episode("tripod", np.zeros(3), rate_hz=20.0)
    for f in frames[:: max(1, len(frames) // 3)]:
        _, residual, q = r.step(f.keypoints)
        assert np.isfinite(residual)
        np.testing.assert_allclose(q, shadow.constrain(q), atol=1e-5)
        assert np.all(q >= shadow.safe_lower - 1e-5) and np.all(q <= shadow.safe_upper + 1e-5)


# ----------------------------------------------------------------------------- bad couplings


def test_a_declared_coupling_the_mjcf_lacks_is_named(tmp_path):
    root = copy_hand(tmp_path)
    edit(root / "right_hand.xml", '<joint name="couple_FF" joint1="FFJ1" joint2="FFJ2" polycoef="0 1 0 0 0"/>', "")
    with pytest.raises(AssetError, match=r"couplings.0.*no equality coupling FFJ1 to FFJ2"):
        load_hand(root)


def test_an_mjcf_coupling_hand_yaml_omits_is_never_dropped(tmp_path):
    root = copy_hand(tmp_path)
    edit(root / "hand.yaml", "  - {joint: MFJ1, follows: MFJ2}\n", "")
    with pytest.raises(AssetError, match=r"couples MFJ1 to MFJ2 .*add them to 'couplings'"):
        load_hand(root)


def test_a_coupling_ratio_disagreeing_with_the_mjcf_is_named(tmp_path):
    root = copy_hand(tmp_path)
    edit(root / "hand.yaml", "{joint: RFJ1, follows: RFJ2}", "{joint: RFJ1, follows: RFJ2, ratio: 0.5}")
    with pytest.raises(ConfigError, match=r"couplings.2.*ratio 0.5"):
        load_hand(root)


def test_unknown_joints_in_couplings_held_and_per_joint_are_named(tmp_path):
    root = copy_hand(tmp_path)
    edit(root / "hand.yaml", "{name: WRJ1, value: 0.0}", "{name: WRJ9, value: 0.0}")
    with pytest.raises(ConfigError, match=r"held_joints.1.*WRJ9"):
        load_hand(root)
    root = copy_hand(tmp_path / "b")
    edit(root / "hand.yaml", "    WRJ1: {kp: 20.0", "    XXJ1: {kp: 20.0")
    with pytest.raises(ConfigError, match=r"actuator.per_joint.*XXJ1"):
        load_hand(root)


def test_a_grasp_file_with_another_hands_dof_gets_one_message(tmp_path, shadow):
    import yaml
    from typer.testing import CliRunner

    from dexfactory.cli import app
    from dexfactory.errors import DataError

    with pytest.raises(DataError, match=r"x.yaml: grasp_q has 16 values per grasp, but hand 'shadow' has 24 joints"):
        shadow.check_joint_vectors("x.yaml", grasp_q=np.zeros((3, 16)))
    shadow.check_joint_vectors("x.yaml", grasp_q=np.zeros((3, 24)))
    examples = yaml.safe_load((tree("scenes") / "grasps" / "examples.yaml").read_text())
    entry = dict(examples["grasps"][0], hand="shadow")
    path = tmp_path / "grasps.yaml"
    path.write_text(yaml.safe_dump({"grasps": [entry]}))
    r = CliRunner().invoke(app, ["validate", str(path), "--replicas", "0"])
    assert isinstance(r.exception, DataError)   # main() prints it as one line and exits 2
    assert "pregrasp_q has 16 values per grasp, but hand 'shadow' has 24 joints" in str(r.exception)


def test_stage_2_squeeze_and_pregrasp_move_only_what_the_hand_can_move(shadow):
    """Stage 2's squeeze and pregrasp step the free joints: a coupled joint moves with its leader
    (the torque on the tendon-coupled pair is shared by both servos), the held wrist stays, so the
    vectors that are measured (clearance, penetration) are the ones stored and validated."""
    from dexfactory.scene.assemble import assemble, place_hand
    from dexfactory.scene.objects import load_object_set
    from dexfactory.synth.config import RefineConfig
    from dexfactory.synth.refine import _pregrasp, _squeeze, scene_info

    ball = next(o for o in load_object_set("household") if o.id == "tennis_ball")
    scene = assemble(shadow, ball, scale=1.0, object_joint="fixed")
    info = scene_info(scene)
    m, data = scene.model, mujoco.MjData(scene.model)
    q = shadow.constrain(np.clip(0.5 * (shadow.lower + shadow.upper), shadow.safe_lower, shadow.safe_upper))
    ffdistal = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "ffdistal")
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "index_tip")
    root_quat = np.array([1.0, 0.0, 0.0, 0.0])
    place_hand(scene, data, np.zeros(3), root_quat, q)
    normal = -data.xmat[ffdistal].reshape(3, 3)[:, 1]  # the pad's outward normal (-y of the link)
    radius = -float(ball.signed_distance(np.zeros((1, 3)), scale=1.0)[0])
    root_pos = -data.site_xpos[site] - normal * (radius + 0.01)  # the ball 1 cm beyond the index pad
    place_hand(scene, data, root_pos, root_quat, q)
    tip = data.site_xpos[site].copy()
    # one contact on the distal link, pressing along the pad's outward normal
    forces = np.array([2.0 * normal])
    squeeze = _squeeze(scene, data, info, q, tip[None], np.array([ffdistal]), forces, np.array([True]), RefineConfig())
    j1, j2 = shadow.joint_names.index("FFJ1"), shadow.joint_names.index("FFJ2")
    assert abs(squeeze[j1] - q[j1]) > 1e-3                     # the distal joint squeezes
    np.testing.assert_allclose(squeeze, shadow.constrain(squeeze), atol=1e-12)   # J1 = J2, wrist held
    assert np.all(squeeze[:2] == 0.0)
    # the coupled pair delivers the torque its two servos share: (tau1 + tau2) / (2 kp) each
    jacp = np.zeros((3, m.nv))
    mujoco.mj_jac(m, data, jacp, None, tip, ffdistal)
    tau = (jacp.T @ forces[0])[scene.hand_dof_adr]
    np.testing.assert_allclose(squeeze[j2] - q[j2], (tau[j1] + tau[j2]) / (2 * info.kp[j2]), rtol=1e-9)

    pre, clearance = _pregrasp(scene, data, info, root_pos, root_quat, q, RefineConfig())
    np.testing.assert_allclose(pre, shadow.constrain(pre), atol=1e-12)
    assert np.all(pre[:2] == 0.0) and np.linalg.norm(pre - q) > 0.05   # the fingers opened, not the wrist


def test_stage_2_squeezes_with_the_hands_force_unless_the_job_sets_one(shadow, tmp_path):
    from dexfactory.synth.config import load_config
    from dexfactory.synth.context import _with_hand_squeeze

    default = load_config()
    assert default.refine.squeeze_normal_force == 2.0
    assert _with_hand_squeeze(default, shadow).refine.squeeze_normal_force == shadow.config.actuator.squeeze_force == 8.0
    assert _with_hand_squeeze(default, load_hand("allegro")) is default
    own = tmp_path / "job.yaml"
    own.write_text("refine: {squeeze_normal_force: 3.0}\n")
    assert _with_hand_squeeze(load_config(own), shadow).refine.squeeze_normal_force == 3.0


def test_scenes_show_renders_the_shadow_hand(tmp_path):
    from PIL import Image
    from typer.testing import CliRunner

    from dexfactory.cli import app

    png = tmp_path / "shadow.png"
    r = CliRunner().invoke(app, ["scenes", "show", "shadow", "--out", str(png)])
    assert r.exit_code == 0, r.output
    assert "24 joints" in r.output and "LFJ5" in r.output
    img = np.asarray(Image.open(png).convert("L"))
    assert img.shape[1] > img.shape[0] > 100 and len(np.unique(img)) > 20
