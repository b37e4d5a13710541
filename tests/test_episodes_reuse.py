"""The episode speed-ups change no frame: a shared frame renderer renders each episode's model as
a fresh ``mujoco.Renderer`` would, the tactile padding to the job's part counts is masked, and
the raised table (``table_height``) carries the object and hand with it."""

from __future__ import annotations

import numpy as np
import pytest

from dexfactory.episodes.config import EpisodeConfig


@pytest.fixture(scope="module")
def cube_scene(leap):
    from dexfactory.scene.objects import get_object
    from dexfactory.validate.lift import tabletop_physics, tabletop_scene

    return tabletop_scene(leap, get_object("cube_5cm"), 1.0, tabletop_physics(timestep=0.002))


def _reference_frames(model, data, cam, opt, width, height):
    """RGB and uint16-mm depth as the episodes rendered them before: a fresh ``mujoco.Renderer``, two passes."""
    import mujoco

    from dexfactory.episodes.rollout import MAX_DEPTH_M

    with mujoco.Renderer(model, height, width) as r:
        def update():
            r.update_scene(data, cam, opt)
            r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
            r.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0

        update()
        rgb = r.render().copy()
        r.enable_depth_rendering()
        update()
        d = r.render()
    return rgb, np.where(d < MAX_DEPTH_M, np.clip(np.rint(d * 1000.0), 0, 65535), 0).astype(np.uint16)


def test_shared_frame_renderer_matches_a_fresh_renderer_per_episode(cube_scene, example_groups):
    import mujoco

    from dexfactory.episodes.rollout import CAMERA_VIEWS, FrameRenderer, _visual_setup, apply_world_params
    from dexfactory.randomize import draw, load_preset

    w, h = 48, 36
    renderer = None
    try:
        for seed in (1, 2):  # two episodes' models (table height, light) through one renderer
            params = draw(load_preset("default"), 1, seed)
            model = apply_world_params(cube_scene, params)
            opt = _visual_setup(cube_scene, model, float(params.light_intensity[0]), w, h)
            data = mujoco.MjData(model)
            mujoco.mj_forward(model, data)
            if renderer is None:
                renderer = FrameRenderer(model, w, h)
            cam = mujoco.MjvCamera()
            cam.type = mujoco.mjtCamera.mjCAMERA_FREE
            offset, cam.distance, cam.azimuth, cam.elevation = CAMERA_VIEWS["overview"]
            cam.lookat[:] = np.asarray(offset) + data.xpos[cube_scene.object_body]
            rgb, depth = np.empty((h, w, 3), np.uint8), np.empty((h, w), np.uint16)
            renderer.render(model, data, cam, opt, rgb, depth)
            ref_rgb, ref_depth = _reference_frames(model, data, cam, opt, w, h)
            np.testing.assert_array_equal(rgb, ref_rgb)
            np.testing.assert_array_equal(depth, ref_depth)
            assert (depth > 0).mean() > 0.3 and rgb.std() > 5  # the table and cube are in view
        from dexfactory.episodes.rollout import roll_episode
        from dexfactory.errors import SimulationError

        grasp = example_groups[("leap", "cube_5cm")].grasps.take([0])
        with pytest.raises(SimulationError, match="renderer is 48x36"):  # a renderer of another size
            roll_episode(cube_scene, grasp, params, EpisodeConfig(width=32, height=24), np.random.default_rng(0),
                         renderer=renderer)
    finally:
        if renderer is not None:
            renderer.close()


def test_tactile_padding_to_the_jobs_part_counts_leaves_frames_unchanged():
    from dexfactory.episodes.job import tactile_counts
    from dexfactory.scene.objects import get_object
    from dexfactory.tactile import object_arrays, render_batch
    from dexfactory.tactile.geometry import group_counts

    counts = tactile_counts("household", ["tennis_ball", "cube_5cm", "tennis_ball"])
    assert counts == {"sphere": 1, "box": 1, "capsule": 0, "mesh": 0, "planes": 1}
    cfg = EpisodeConfig().tactile.model_copy(update={"width": 8, "height": 6})
    ball = get_object("tennis_ball")
    padded = object_arrays(ball, 1.0, min_counts=counts)
    assert group_counts(padded) != group_counts(object_arrays(ball, 1.0))  # a box row was added
    top = float(padded.groups["sphere"].size[0, 0]) + 0.0015  # a pad 1.5 mm into the ball's top (either facing)
    pad_pos = np.array([[[0.0, 0.0, top], [0.0, 0.0, top], [0.2, 0.0, 0.0]]] * 2)
    pad_quat = np.array([[[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]]] * 2)
    obj_pos, obj_quat = np.zeros((2, 3)), np.tile([1.0, 0.0, 0.0, 0.0], (2, 1))
    native = render_batch(pad_pos, pad_quat, obj_pos, obj_quat, object_arrays(ball, 1.0), cfg)
    same = render_batch(pad_pos, pad_quat, obj_pos, obj_quat, padded, cfg)
    assert np.asarray(native.depth)[:, :2].max() > 0 and np.asarray(native.depth)[:, 2].max() == 0
    np.testing.assert_array_equal(np.asarray(native.depth), np.asarray(same.depth))
    np.testing.assert_array_equal(np.asarray(native.force), np.asarray(same.force))


def test_placement_and_lift_test_follow_a_raised_table(allegro, example_groups):
    from dexfactory.randomize import nominal
    from dexfactory.scene.objects import get_object
    from dexfactory.validate.lift import lift_test, tabletop_placement

    cube = get_object("cube_5cm")
    g = example_groups[("allegro", "cube_5cm")].grasps.take([0])
    low = tabletop_placement(allegro, cube, g, float(g.object_scale[0]))
    high = tabletop_placement(allegro, cube, g, float(g.object_scale[0]), table_height=0.05)
    np.testing.assert_allclose(high.obj_pos - low.obj_pos, [[0.0, 0.0, 0.05]], atol=1e-12)
    np.testing.assert_allclose(high.mocap_pos - low.mocap_pos, [[[0.0, 0.0, 0.05]]], atol=1e-12)
    params = nominal(1, object_mass=cube.mass)
    params.table_height[:] = 0.05
    held = lift_test(allegro, cube, g, params=params)  # the object used to start 5 cm inside the table
    assert held.success[0] and 0.08 < held.lift_height[0] < 0.12
