"""Physics and parity of the tactile renderer on hand-written primitives (no scene needed)."""

from __future__ import annotations

import numpy as np
import pytest

from dexfactory.errors import AssetError, DexfactoryError
from dexfactory.tactile import (
    Primitive,
    TactileConfig,
    object_arrays,
    render_batch,
    stack_object_arrays,
    to_rgb,
    to_uint8,
)
from dexfactory.scene.frames import quat_to_mat
from dexfactory.scene.objects import ellipsoid_vertices
from tactile_oracle import render_numpy

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])
R, DELTA = 0.010, 0.001  # sphere radius and press depth


def flat_pad(n_sensors: int = 1):
    """Pads at the world origin facing +z (one world)."""
    return np.zeros((1, n_sensors, 3)), np.tile(IDENTITY, (1, n_sensors, 1))


def press(parts, obj_pos, config, obj_quat=IDENTITY):
    pad_pos, pad_quat = flat_pad()
    frame = render_batch(pad_pos, pad_quat, np.asarray(obj_pos, float)[None], np.asarray(obj_quat, float)[None],
                         object_arrays(parts), config)
    return frame.numpy()


def pitch(config: TactileConfig) -> float:
    return max(config.pad_size[0] / config.width, config.pad_size[1] / config.height)


def patch_radius(mask: np.ndarray, config: TactileConfig) -> float:
    """Radius of the circle with the patch's area."""
    cell = config.pad_size[0] / config.width * config.pad_size[1] / config.height
    return float(np.sqrt(mask.sum() * cell / np.pi))


SPHERE = [Primitive("sphere", np.array([R]))]


def test_sphere_patch_radius_is_sqrt_2r_delta():
    config = TactileConfig(contact_threshold=0.0)
    frame = press(SPHERE, [0, 0, R - DELTA], config)
    assert abs(patch_radius(frame.depth[0, 0] > 0, config) - np.sqrt(2 * R * DELTA)) < pitch(config)
    # The 0.5 mm contact map is the circle where the sphere is deeper than the threshold.
    default = TactileConfig()
    frame = press(SPHERE, [0, 0, R - DELTA], default)
    expected = np.sqrt(R**2 - (R - DELTA + default.contact_threshold) ** 2)
    assert abs(patch_radius(frame.contact[0, 0], default) - expected) < pitch(default)
    assert frame.in_contact[0, 0]


def test_sphere_depth_peaks_at_delta_under_the_centre():
    config = TactileConfig()
    frame = press(SPHERE, [0, 0, R - DELTA], config)
    depth = frame.depth[0, 0]
    # Taxel centres sit half a cell from the sphere axis: depth there is delta - rho^2 / (2 r).
    rho_sq = (config.pad_size[0] / config.width / 2) ** 2 + (config.pad_size[1] / config.height / 2) ** 2
    assert depth.max() == pytest.approx(DELTA - rho_sq / (2 * R), abs=2e-7)
    j, i = np.unravel_index(depth.argmax(), depth.shape)
    assert j in (config.height // 2 - 1, config.height // 2) and i in (config.width // 2 - 1, config.width // 2)
    # Radial profile: sqrt(r^2 - rho^2) - (r - delta) everywhere on the pad.
    xs = (np.arange(config.width) + 0.5) / config.width * config.pad_size[0] - config.pad_size[0] / 2
    ys = config.pad_size[1] / 2 - (np.arange(config.height) + 0.5) / config.height * config.pad_size[1]
    X, Y = np.meshgrid(xs, ys)
    analytic = np.clip(np.sqrt(np.maximum(R**2 - X**2 - Y**2, 0)) - (R - DELTA), 0, None)
    np.testing.assert_allclose(depth, analytic, atol=1e-6)


def test_no_contact_when_the_object_is_1mm_away():
    frame = press(SPHERE, [0, 0, R + 0.001], TactileConfig())
    assert not frame.depth.any() and not frame.contact.any() and not frame.in_contact.any()
    assert frame.force[0, 0] == 0.0
    assert np.isnan(frame.centroid).all()


def test_object_behind_the_pad_is_not_seen():
    # Entirely below the gel layer (inside/behind the finger): no reading.
    frame = press(SPHERE, [0, 0, -R - 0.004], TactileConfig())
    assert not frame.depth.any()


def test_force_is_stiffness_times_indented_volume_and_centroid_follows_the_sphere():
    config = TactileConfig(width=64, height=48)
    offset = np.array([0.002, -0.001])
    frame = press(SPHERE, [*offset, R - DELTA], config)
    cap_volume = np.pi * DELTA**2 * (3 * R - DELTA) / 3
    assert frame.force[0, 0] == pytest.approx(config.stiffness * cap_volume, rel=0.02)
    np.testing.assert_allclose(frame.centroid[0, 0], offset, atol=2e-5)


def test_box_edge_gives_a_line_patch():
    config = TactileConfig()
    half = np.array([0.01, 0.03, 0.01])  # long along pad y
    delta = 0.002
    quat = np.array([np.cos(np.pi / 8), 0.0, np.sin(np.pi / 8), 0.0])  # 45 deg about y: an edge faces the pad
    box = [Primitive("box", half)]
    frame = press(box, [0, 0, half[0] * np.sqrt(2) - delta], config, obj_quat=quat)
    contact = frame.contact[0, 0]
    assert contact.any(axis=1).all(), "the edge crosses the whole pad"
    widths = contact.sum(axis=1) * config.pad_size[0] / config.width
    assert np.ptp(widths) == 0, "a straight edge: the same width on every row"
    assert abs(widths[0] - 2 * (delta - config.contact_threshold)) <= config.pad_size[0] / config.width
    # Depth falls off linearly (45 deg faces): delta - |x|.
    xs = (np.arange(config.width) + 0.5) / config.width * config.pad_size[0] - config.pad_size[0] / 2
    np.testing.assert_allclose(frame.depth[0, 0, 5], np.clip(delta - np.abs(xs), 0, None), atol=1e-6)


def test_capsule_side_gives_a_cylindrical_profile():
    config = TactileConfig()
    radius, delta = 0.004, 0.001
    lying = np.array([np.cos(np.pi / 4), 0.0, np.sin(np.pi / 4), 0.0])  # axis along pad x
    capsule = [Primitive("capsule", np.array([radius, 0.03]))]
    frame = press(capsule, [0, 0, radius - delta], config, obj_quat=lying)
    ys = config.pad_size[1] / 2 - (np.arange(config.height) + 0.5) / config.height * config.pad_size[1]
    analytic = np.clip(np.sqrt(np.maximum(radius**2 - ys**2, 0)) - (radius - delta), 0, None)
    for column in (0, config.width // 2, config.width - 1):
        np.testing.assert_allclose(frame.depth[0, 0, :, column], analytic, atol=1e-6)


CUBE_VERTICES = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)


def random_quats(rng, n):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def facing_pads(rng, obj_pos, n_sensors, standoff):
    """Random pads whose normal line passes near the object, ``standoff`` from its centre."""
    quat = random_quats(rng, len(obj_pos) * n_sensors).reshape(len(obj_pos), n_sensors, 4)
    normal = quat_to_mat(quat)[..., 2]
    pos = obj_pos[:, None] - standoff * normal + rng.normal(size=normal.shape) * 0.002
    return pos, quat


def test_convex_mesh_cube_matches_the_analytic_box():
    rng = np.random.default_rng(1)
    half = np.array([0.012, 0.008, 0.010])
    box = object_arrays([Primitive("box", half, np.array([0.001, 0.0, -0.002]), random_quats(rng, 1)[0])])
    part = box.groups["box"].quat[0]
    mesh = object_arrays([Primitive("mesh", pos=np.array([0.001, 0.0, -0.002]), quat=part, vertices=CUBE_VERTICES * half)])
    assert mesh.groups["mesh"].planes.shape[1] == 6, "coplanar hull facets are merged into 6 planes"
    obj_pos = rng.normal(size=(8, 3)) * 0.002
    obj_quat = random_quats(rng, 8)
    pad_pos, pad_quat = facing_pads(rng, obj_pos, 3, 0.011)
    config = TactileConfig()
    a = render_batch(pad_pos, pad_quat, obj_pos, obj_quat, box, config).numpy()
    b = render_batch(pad_pos, pad_quat, obj_pos, obj_quat, mesh, config).numpy()
    assert a.contact.any() and (~a.contact).any(), "the poses give partial contact"
    np.testing.assert_allclose(a.depth, b.depth, atol=1e-6)


def compound():
    rng = np.random.default_rng(7)
    q = random_quats(rng, 5)
    return [
        Primitive("sphere", np.array([0.012]), np.array([0.01, 0.0, 0.0]), q[0]),
        Primitive("box", np.array([0.010, 0.006, 0.008]), np.array([-0.01, 0.003, 0.0]), q[1]),
        Primitive("capsule", np.array([0.004, 0.010]), np.array([0.0, 0.01, 0.005]), q[2]),
        Primitive("mesh", pos=np.array([0.0, -0.01, 0.0]), quat=q[3], vertices=ellipsoid_vertices([0.010, 0.005, 0.007])),
        Primitive("mesh", pos=np.array([0.0, 0.0, -0.01]), quat=q[4], vertices=CUBE_VERTICES * [0.01, 0.007, 0.013]),
    ]


@pytest.mark.parametrize("surface_offset", [0.0, 0.001])
def test_jitted_vmapped_path_matches_the_numpy_reference(surface_offset):
    rng = np.random.default_rng(3)
    arrays = object_arrays(compound())
    obj_pos = rng.normal(size=(6, 3)) * 0.003
    obj_quat = random_quats(rng, 6)
    pad_pos, pad_quat = facing_pads(rng, obj_pos, 3, 0.012)
    config = TactileConfig(surface_offset=surface_offset)
    fast = render_batch(pad_pos, pad_quat, obj_pos, obj_quat, arrays, config).numpy()
    ref = render_numpy(pad_pos, pad_quat, obj_pos, obj_quat, arrays, config)
    assert fast.depth.dtype == np.float32 and fast.depth.shape == (6, 3, 24, 32)
    assert 0.1 < (ref.depth > 0).mean() < 0.9 and (ref.depth == config.thickness).any()
    np.testing.assert_allclose(fast.depth, ref.depth, atol=1e-6)
    near_threshold = np.abs(ref.depth - config.contact_threshold) < 1e-6
    assert np.array_equal(fast.contact[~near_threshold], ref.contact[~near_threshold])
    np.testing.assert_allclose(fast.force, ref.force, rtol=1e-4, atol=1e-5)
    assert np.array_equal(fast.in_contact, ref.in_contact)
    np.testing.assert_allclose(fast.centroid, ref.centroid, atol=1e-6)


def test_per_world_objects_and_scales_match_one_world_at_a_time():
    rng = np.random.default_rng(4)
    parts = compound()
    scales = [0.8, 1.0, 1.2]
    obj_pos = rng.normal(size=(3, 3)) * 0.002
    obj_quat = random_quats(rng, 3)
    pad_pos, pad_quat = facing_pads(rng, obj_pos, 2, 0.012)
    config = TactileConfig()
    stacked = stack_object_arrays([parts, SPHERE, parts], scales)
    batched = render_batch(pad_pos, pad_quat, obj_pos, obj_quat, stacked, config).numpy()
    for b, (obj, scale) in enumerate(zip([parts, SPHERE, parts], scales)):
        single = render_batch(pad_pos[b : b + 1], pad_quat[b : b + 1], obj_pos[b : b + 1], obj_quat[b : b + 1],
                              object_arrays(obj, scale), config).numpy()
        np.testing.assert_allclose(batched.depth[b], single.depth[0], atol=1e-7)


def test_surface_offset_moves_the_gel_surface_out():
    touching = press(SPHERE, [0, 0, R], TactileConfig(surface_offset=DELTA))
    pressed = press(SPHERE, [0, 0, R - DELTA], TactileConfig())
    np.testing.assert_allclose(touching.depth, pressed.depth, atol=1e-7)


def test_per_sensor_pad_size_and_thickness():
    config = TactileConfig()
    pad_pos, pad_quat = flat_pad(2)
    frame = render_batch(pad_pos, pad_quat, np.array([[0, 0, R - 0.004]]), IDENTITY[None], object_arrays(SPHERE),
                         config, pad_size=[[0.02, 0.016], [0.04, 0.032]], thickness=[0.003, 0.005]).numpy()
    assert frame.depth[0, 0].max() == pytest.approx(0.003)
    rho_sq = (0.04 / 32 / 2) ** 2 + (0.032 / 24 / 2) ** 2  # nearest taxel centre to the axis
    assert frame.depth[0, 1].max() == pytest.approx(np.sqrt(R**2 - rho_sq) - (R - 0.004), abs=1e-6)


def test_digit_resolution_320x240():
    config = TactileConfig(width=320, height=240, contact_threshold=0.0)
    frame = press(SPHERE, [0, 0, R - DELTA], config)
    assert frame.depth.shape == (1, 1, 240, 320)
    # At this pitch (0.0625 mm) the exact chord radius sqrt(2 r delta - delta^2) is resolved.
    assert abs(patch_radius(frame.depth[0, 0] > 0, config) - np.sqrt(2 * R * DELTA - DELTA**2)) < pitch(config)
    assert frame.depth.max() == pytest.approx(DELTA, abs=1e-6)


def test_uint8_and_rgb_images():
    config = TactileConfig()
    frame = press(SPHERE, [0, 0, R - DELTA], config)
    depth8 = to_uint8(frame.depth, config)
    assert depth8.dtype == np.uint8 and depth8.shape == frame.depth.shape
    assert depth8.max() == round(frame.depth.max() / config.thickness * 255) and depth8[0, 0, 0, 0] == 0
    assert to_uint8(np.array([config.thickness * 2, -1.0, np.nan]), config).tolist() == [255, 0, 0]
    rgb = to_rgb(frame.depth, config)
    assert rgb.dtype == np.uint8 and rgb.shape == frame.depth.shape + (3,)
    flat = to_rgb(np.zeros((24, 32)), config)
    assert (flat == flat[0, 0]).all(), "an untouched gel is one uniform colour"
    inside = frame.contact[0, 0]
    assert np.abs(rgb[0, 0][inside].astype(int) - flat[0, 0]).max() > 20, "the contact patch is shaded"
    assert (rgb[0, 0, :4, :4] == flat[0, 0]).all(), "far from the patch the gel looks untouched"
    # Opposite slopes light different LEDs: left and right rims differ in colour.
    row = rgb[0, 0, 12]
    assert not np.array_equal(row[10], row[21])


def test_bad_input_raises_a_clear_error():
    with pytest.raises(AssetError, match="unknown part kind"):
        object_arrays([Primitive("cone", np.array([0.01]))])
    with pytest.raises(AssetError, match="degenerate"):
        object_arrays([Primitive("mesh", vertices=np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float))])
    with pytest.raises(DexfactoryError, match="pad_pos must be"):
        render_batch(np.zeros((1, 3)), np.zeros((1, 4)), np.zeros((1, 3)), IDENTITY[None], object_arrays(SPHERE))
    with pytest.raises(DexfactoryError, match="thickness"):
        pad_pos, pad_quat = flat_pad()
        render_batch(pad_pos, pad_quat, np.zeros((1, 3)), IDENTITY[None], object_arrays(SPHERE), thickness=[-1.0])


def test_large_batches_are_split_into_chunks(monkeypatch):
    import dexfactory.tactile.render as render

    rng = np.random.default_rng(8)
    parts = compound()
    obj_pos = rng.normal(size=(7, 3)) * 0.002
    obj_quat = random_quats(rng, 7)
    pad_pos, pad_quat = facing_pads(rng, obj_pos, 2, 0.012)
    config = TactileConfig()
    for arrays in (object_arrays(parts), stack_object_arrays([parts] * 7, np.linspace(0.9, 1.1, 7))):
        whole = render_batch(pad_pos, pad_quat, obj_pos, obj_quat, arrays, config).numpy()
        monkeypatch.setattr(render, "MAX_TAXELS_PER_CALL", 3 * 2 * 32 * 24)  # chunks of 3 worlds
        split = render_batch(pad_pos, pad_quat, obj_pos, obj_quat, arrays, config).numpy()
        monkeypatch.undo()
        assert split.depth.shape == whole.depth.shape == (7, 2, 24, 32)
        # Same maths; XLA may round differently at another batch size (float32 ulps).
        np.testing.assert_allclose(split.depth, whole.depth, atol=1e-7)
        np.testing.assert_allclose(split.force, whole.force, rtol=1e-5)
        np.testing.assert_allclose(split.centroid, whole.centroid, atol=1e-7)
        assert np.array_equal(split.in_contact, whole.in_contact)
