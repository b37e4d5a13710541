"""Tactile frames from real assembled MuJoCo scenes (the hands and objects of scenes/)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from dexfactory.scene.hands import load_hand
from dexfactory.scene.objects import get_object
from dexfactory.tactile import render_from_mujoco, sensor_specs
from dexfactory.tactile.cli import app
from dexfactory.tactile.mujoco_io import render_grasps
from dexfactory.tactile.panel import tactile_panel
from dexfactory.tactile.press import press_scene


def open_hand(hand) -> np.ndarray:
    return np.clip(np.zeros(hand.dof), hand.safe_lower, hand.safe_upper)


@pytest.mark.parametrize("hand_name", ["allegro", "leap"])
def test_ball_on_the_index_pad_touches_only_the_index_sensor(hand_name):
    hand = load_hand(hand_name)
    ball = get_object("tennis_ball")
    fingers = [s.finger for s in sensor_specs(hand)]
    assert fingers == ["thumb", "index", "middle"]
    scene, data = press_scene(hand, ball, "index", 0.001, q=open_hand(hand))
    frame = render_from_mujoco(scene.model, data, hand, ball)
    index = fingers.index("index")
    assert frame.in_contact.tolist() == [f == "index" for f in fingers]
    assert frame.force[index] > 1.0 and np.all(np.delete(frame.force, index) == 0)
    # Pressed 1 mm along the pad normal through the pad centre: peak ~1 mm, centred.
    assert frame.depth[index].max() == pytest.approx(0.001, abs=2e-5)
    np.testing.assert_allclose(frame.centroid[index], 0.0, atol=2e-4)
    # The assembled model really holds the ball where the tactile model sees it: MuJoCo's
    # collision check finds the ball against the index fingertip collider.
    touching = {mujoco.mj_id2name(scene.model, mujoco.mjtObj.mjOBJ_BODY, scene.model.geom_bodyid[c.geom[i]])
                for c in data.contact[: data.ncon] for i in (0, 1)}
    assert "object" in touching


def test_ball_1mm_off_the_pad_gives_no_contact():
    hand = load_hand("allegro")
    ball = get_object("tennis_ball")
    scene, data = press_scene(hand, ball, "index", -0.001, q=open_hand(hand))
    frame = render_from_mujoco(scene.model, data, hand, ball)
    assert not frame.in_contact.any() and not frame.depth.any()


def test_grasp_records_render_like_the_live_scene():
    hand = load_hand("allegro")
    ball = get_object("tennis_ball")
    q = open_hand(hand)
    scene, data = press_scene(hand, ball, "index", 0.0015, q=q)
    live = render_from_mujoco(scene.model, data, hand, ball)
    # The same configuration as a grasp record: hand root pose in the object frame.
    obj_rot = data.xmat[scene.object_body].reshape(3, 3)
    root = scene.hand_bodies[0]
    root_pos = (data.xpos[root] - data.xpos[scene.object_body]) @ obj_rot
    inv, root_quat = np.empty(4), np.empty(4)
    mujoco.mju_negQuat(inv, data.xquat[scene.object_body])
    mujoco.mju_mulQuat(root_quat, inv, data.xquat[root])
    stored = render_grasps(hand, ball, root_pos[None], root_quat[None], q[None])
    assert stored.depth.shape == (1, 3, 24, 32)
    np.testing.assert_allclose(stored.depth[0], live.depth, atol=1e-6)


def test_panel_and_cli_write_pngs(tmp_path):
    hand = load_hand("allegro")
    ball = get_object("tennis_ball")
    scene, data = press_scene(hand, ball, "index", 0.001, q=open_hand(hand))
    frame = render_from_mujoco(scene.model, data, hand, ball)
    path = tactile_panel(frame, ["thumb", "index", "middle"], tmp_path / "panel.png")
    with Image.open(path) as image:
        assert image.size[0] > 600 and image.size[1] > 600
    out = tmp_path / "cli.png"
    result = CliRunner().invoke(app, ["show", "--hand", "leap", "--object", "egg", "--out", str(out), "--noise", "digit"])
    assert result.exit_code == 0, result.output
    assert out.stat().st_size > 10_000 and "index" in result.output
    grasp = tmp_path / "grasp.yaml"
    grasp.write_text("root_pos: [0.0, 0.0, 0.2]\nroot_quat: [1, 0, 0, 0]\nq: [0.0]\n")
    result = CliRunner().invoke(app, ["show", "--grasp", str(grasp), "--out", str(tmp_path / "g.png")])
    assert result.exit_code != 0 and "16 joints" in str(result.exception)
