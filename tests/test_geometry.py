"""The geometry kernel (dexfactory.scene.geometry): the numpy signed distance and its JAX twin agree,
each kind's line interval ends on the distance's zero set, and every consumer's layout is the kernel's."""

import jax
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dexfactory.scene.frames import quat_to_mat
from dexfactory.scene import geometry
from dexfactory.scene.geometry import (KIND_CODES, PAD_PLANE, GridLines, PaddedObjects, hull_planes, line_interval,
                                       local_signed_distance, object_sdf_jax, pad_parts, padded_signed_distance)
from dexfactory.scene.objects import Part, get_object

F_MAX = 32  # 10 random vertices have at most 16 hull faces


def _random_part(kind: str, data) -> Part:
    floats = st.floats(0.005, 0.05)
    pos = np.array(data.draw(st.lists(st.floats(-0.03, 0.03), min_size=3, max_size=3)))
    quat = np.array(data.draw(st.lists(st.floats(-1, 1), min_size=4, max_size=4)))
    if np.linalg.norm(quat) < 1e-3:
        quat = np.array([1.0, 0.0, 0.0, 0.0])
    quat = quat / np.linalg.norm(quat)
    if kind == "mesh":
        seed = data.draw(st.integers(0, 2**31 - 1))
        verts = np.random.default_rng(seed).normal(size=(10, 3)) * data.draw(floats)
        return Part("mesh", np.zeros(0), pos, quat, verts)
    n = {"sphere": 1, "box": 3, "capsule": 2}[kind]
    size = np.array(data.draw(st.lists(floats, min_size=n, max_size=n)))
    return Part(kind, size, pos, quat)


@jax.jit
def _jax_distances(tree, points):
    return jax.vmap(lambda x: object_sdf_jax(tree, x))(points)


@settings(max_examples=60, deadline=None)
@given(data=st.data(), kinds=st.lists(st.sampled_from(sorted(KIND_CODES)), min_size=1, max_size=3))
def test_numpy_and_jax_signed_distances_agree(data, kinds):
    parts = [_random_part(k, data) for k in kinds]
    arrays = pad_parts(parts, scale=1.0, max_parts=3, max_planes=F_MAX)
    seed = data.draw(st.integers(0, 2**31 - 1))
    points = np.random.default_rng(seed).normal(size=(64, 3)) * 0.05
    expected = padded_signed_distance(arrays, points)
    # the per-part numpy distance (what Part.signed_distance uses) is the kernel's too
    direct = np.min([p.signed_distance(points) for p in parts], axis=0)
    np.testing.assert_allclose(expected, direct, atol=1e-12)
    tree = {"kind": arrays["kind"], "size": arrays["size"].astype(np.float32), "pos": arrays["pos"].astype(np.float32),
            "R": quat_to_mat(arrays["quat"]).astype(np.float32), "planes": arrays["planes"].astype(np.float32)}
    got = np.asarray(_jax_distances(tree, points.astype(np.float32)))
    np.testing.assert_allclose(got, expected, atol=2e-6)


def test_padded_objects_tree_matches_each_objects_layout():
    objs = [get_object("tennis_ball"), get_object("soda_can"), get_object("mug")]
    padded = PaddedObjects.from_objects(objs)
    tree = padded.jax_tree()
    pts = np.random.default_rng(0).normal(size=(32, 3)).astype(np.float32) * 0.06
    for i, obj in enumerate(objs):
        one = jax.tree.map(lambda a, i=i: a[i], tree)
        np.testing.assert_allclose(np.asarray(_jax_distances(one, pts)), obj.signed_distance(pts), atol=2e-6)


@pytest.mark.parametrize("object_id", ["soda_can", "mug"])
def test_tactile_groups_are_the_kernels_layout(object_id):
    from dexfactory.tactile import object_arrays

    obj = get_object(object_id)
    arrays = object_arrays(obj, 1.1)
    layout = pad_parts(obj.parts, 1.1)
    assert list(arrays.groups) == list(KIND_CODES)
    for kind, group in arrays.groups.items():
        rows = np.flatnonzero(layout["kind"] == KIND_CODES[kind])
        assert int(group.valid.sum()) == len(rows)
        np.testing.assert_allclose(group.pos[: len(rows)], layout["pos"][rows], atol=1e-7)
        np.testing.assert_allclose(group.size[: len(rows)], layout["size"][rows], atol=1e-7)
        np.testing.assert_allclose(group.planes[: len(rows)], layout["planes"][rows], rtol=1e-6)
    meshes = [p for p in obj.parts if p.kind == "mesh"]
    assert len(meshes) == int(arrays.groups["mesh"].valid.sum()) > 0


@pytest.mark.parametrize("kind", list(KIND_CODES))
def test_line_interval_ends_lie_on_the_distance_zero_set(kind):
    """Each kind's line interval (the tactile maps) and its signed distance describe one surface."""
    rng = np.random.default_rng(KIND_CODES[kind])
    size = {"sphere": [0.03, 0, 0], "box": [0.03, 0.02, 0.01], "capsule": [0.01, 0.03, 0],
            "mesh": [0, 0, 0]}[kind]
    vertices = rng.normal(size=(40, 3)) * [0.03, 0.02, 0.015]
    planes = hull_planes(vertices) if kind == "mesh" else np.asarray([PAD_PLANE])
    n = 400
    o = rng.normal(size=(n, 3)) * 0.03
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    zero = np.zeros((1, 1))
    lo, hi = line_interval(kind, np.asarray(size, float), planes, GridLines(o, 0 * o, 0 * o, u, zero, zero))
    lo, hi = lo[:, 0, 0], hi[:, 0, 0]
    hit = lo <= hi
    assert 0.1 < hit.mean() < 0.95

    def sdf(t):
        return local_signed_distance(kind, size, o + t[:, None] * u, planes)

    np.testing.assert_allclose(sdf(np.where(hit, lo, 0))[hit], 0.0, atol=1e-9)
    np.testing.assert_allclose(sdf(np.where(hit, hi, 0))[hit], 0.0, atol=1e-9)
    assert np.all(sdf((lo + hi) / 2)[hit] < 0)
    # A line that misses stays outside: sample it densely around the object.
    ts = np.linspace(-0.2, 0.2, 801)
    outside = np.stack([sdf(np.full(n, t)) for t in ts]).min(axis=0)
    assert np.all(outside[~hit] > -1e-12)
    assert set(KIND_CODES) == set(geometry._LINE_INTERVALS), "every kind has a line interval"


@pytest.mark.parametrize("axis_index, hint_index", [(2, 1), (1, 0), (0, 2)])
def test_frame_from_axes_is_a_rotation_with_the_given_axis(axis_index, hint_index):
    from dexfactory.scene.frames import frame_from_axes

    rng = np.random.default_rng(axis_index)
    for axis, hint in zip(rng.normal(size=(20, 3)), rng.normal(size=(20, 3))):
        R = frame_from_axes(axis, hint, axis_index, hint_index)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(R[:, axis_index], axis / np.linalg.norm(axis), atol=1e-12)
        # the hinted column is the hint with its component along the axis removed
        assert np.dot(R[:, hint_index], hint) > 0 and abs(np.dot(R[:, hint_index], R[:, axis_index])) < 1e-12
