"""Tactile frames from real assembled MuJoCo scenes (the hands and objects of scenes/)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import yaml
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


def _pressed_index_record():
    """The index finger pressed 1.5 mm into the tennis ball, and that configuration as a grasp
    record (hand root pose in the object frame)."""
    hand = load_hand("allegro")
    ball = get_object("tennis_ball")
    q = open_hand(hand)
    scene, data = press_scene(hand, ball, "index", 0.0015, q=q)
    obj_rot = data.xmat[scene.object_body].reshape(3, 3)
    root = scene.hand_bodies[0]
    root_pos = (data.xpos[root] - data.xpos[scene.object_body]) @ obj_rot
    inv, root_quat = np.empty(4), np.empty(4)
    mujoco.mju_negQuat(inv, data.xquat[scene.object_body])
    mujoco.mju_mulQuat(root_quat, inv, data.xquat[root])
    return hand, ball, q, scene, data, root_pos, root_quat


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


def test_grasp_records_render_like_the_live_scene(tmp_path):
    hand, ball, q, scene, data, root_pos, root_quat = _pressed_index_record()
    live = render_from_mujoco(scene.model, data, hand, ball)
    stored = render_grasps(hand, ball, root_pos[None], root_quat[None], q[None])
    assert stored.depth.shape == (1, 3, 24, 32)
    np.testing.assert_allclose(stored.depth[0], live.depth, atol=1e-6)
    # The CLI renders the same grasp from a grasp file.
    grasp = tmp_path / "grasp.yaml"
    grasp.write_text(yaml.safe_dump({"root_pos": root_pos.tolist(), "root_quat": root_quat.tolist(), "q": q.tolist()}))
    result = CliRunner().invoke(app, ["show", "--grasp", str(grasp), "--object", "tennis_ball", "--out", str(tmp_path / "g.png")])
    assert result.exit_code == 0, result.output
    assert f"index {live.force[1]:.2f}" in result.output and "thumb 0.00" in result.output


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


@pytest.mark.parametrize("object_id", ["mug", "water_bottle", "egg", "juice_box", "screwdriver"])
def test_depth_agrees_with_the_objects_own_signed_distance(object_id):
    """Independent check against scene.objects' SDF: the surface sits where the depth says."""
    from dexfactory.scene.frames import quat_to_mat
    from dexfactory.tactile import TactileConfig, object_arrays, render_batch
    from dexfactory.tactile.geometry import entry_distance

    obj = get_object(object_id)
    scale = 1.1
    rng = np.random.default_rng(5)
    n = 6
    quat = rng.normal(size=(n, 1, 4))
    quat /= np.linalg.norm(quat, axis=-1, keepdims=True)
    rot = quat_to_mat(quat)  # (n,1,3,3) pad -> world (= object frame: object at the origin)
    # Pads facing the object centre from a random direction, touching its surface there.
    centre = obj.bounds(scale).mean(axis=0)
    arrays = object_arrays(obj, scale)
    pad_pos = np.empty((n, 1, 3))
    for i in range(n):
        normal = rot[i, 0, :, 2]
        far = centre - 0.5 * normal
        pad_pos[i, 0] = far + (entry_distance(arrays, far[None], normal)[0] + 0.0015) * normal
    config = TactileConfig()
    frame = render_batch(pad_pos, quat, np.zeros((n, 3)), np.tile([1.0, 0, 0, 0], (n, 1)), arrays, config).numpy()
    xs = (np.arange(config.width) + 0.5) / config.width * config.pad_size[0] - config.pad_size[0] / 2
    ys = config.pad_size[1] / 2 - (np.arange(config.height) + 0.5) / config.height * config.pad_size[1]
    X, Y = np.meshgrid(xs, ys)
    eps = 5e-5
    for i in range(n):
        r = rot[i, 0]
        base = pad_pos[i, 0] + X[..., None] * r[:, 0] + Y[..., None] * r[:, 1]  # (H, W, 3)
        depth = frame.depth[i, 0]

        def sdf(z):
            return obj.signed_distance((base + np.asarray(z)[..., None] * r[:, 2]).reshape(-1, 3), scale).reshape(depth.shape)

        partial = (depth > eps) & (depth < config.thickness - eps)
        assert partial.sum() > 20
        # The object fills the line outward of its surface point and not below it (towards the gel base).
        assert np.mean(sdf(-depth + eps)[partial] < 0) > 0.98
        assert np.mean(sdf(-depth - eps)[partial] > 0) > 0.98
        # Where the depth is 0, the gel layer is free of the object.
        free = depth == 0
        for z in np.linspace(-config.thickness, 0, 7):
            assert (sdf(np.full(depth.shape, z))[free] > -1e-9).all()


def test_scene_renderer_of_the_job_matches_render_grasps():
    """The synthesis job's path (scene kinematics, padded batches) gives the maps render_grasps gives."""
    from dexfactory.scene.assemble import assemble
    from dexfactory.tactile import TactileConfig
    from dexfactory.tactile.mujoco_io import render_scene_grasps, set_counts

    hand, ball, q, scene, data, root_pos, root_quat = _pressed_index_record()
    fixed = assemble(hand, ball, object_joint="fixed")
    pos, quat, qs = np.stack([root_pos] * 3), np.stack([root_quat] * 3), np.stack([q, q, q])
    depth, contact = render_scene_grasps(fixed, pos, quat, qs, TactileConfig(),
                                         min_counts=set_counts([ball, get_object("mug")]))
    stored = render_grasps(hand, ball, pos, quat, qs)
    assert depth.shape == (3, 3, 24, 32) and depth.dtype == np.float32 and contact.dtype == bool
    np.testing.assert_allclose(depth, stored.depth, atol=1e-6)
    assert depth[:, 1].max() > 1e-3 and contact[:, 1].any() and (contact == stored.contact).mean() > 0.999
    empty_d, empty_c = render_scene_grasps(fixed, pos[:0], quat[:0], qs[:0], TactileConfig())
    assert empty_d.shape == (0, 3, 24, 32) and empty_c.shape == (0, 3, 24, 32)
