"""Stage-1 global object alignment on real templates and objects (small batches, few steps)."""

import numpy as np
import pytest

from dexfactory.errors import ConfigError
from dexfactory.scene.hands import load_hand
from dexfactory.scene.objects import ObjectAsset, Part
from dexfactory.scene.frames import axis_angle, mat_to_quat, quat_to_mat, rotation_between
from dexfactory.scene.geometry import PaddedObjects
from dexfactory.synth import align as A
from dexfactory.synth.templates import load_templates, template_arrays

CFG = A.AlignConfig(steps=30, batch_size=8, qp_iters=100)  # one chunk shape for every call below


def sphere(radius, name="ball"):
    return ObjectAsset(name, "ball", 2 * radius, 0.1, (Part("sphere", np.array([radius]), np.zeros(3),
                                                            np.array([1.0, 0, 0, 0])),))


@pytest.fixture(scope="module")
def allegro():
    return load_hand("allegro")


@pytest.fixture(scope="module")
def pinch_and_power(allegro):
    return load_templates(allegro, types=[24, 11])


@pytest.fixture(scope="module")
def result(allegro, pinch_and_power):
    # One sphere sized like each template's reference primitive.
    objs = [sphere(t.reference_object.size[0], f"ball_{t.feix_id}") for t in pinch_and_power]
    return A.align(allegro, pinch_and_power, objs, n_seeds=8, seed=0, scale_range=(0.8, 1.2), config=CFG), objs


def test_sphere_converges_onto_pinch_and_power_sphere_templates(result, pinch_and_power):
    res, _ = result
    for ti in range(len(pinch_and_power)):
        own = (res.template_index == ti) & (res.object_index == ti)
        assert res.contact_error[own].min() < 1e-3
        assert res.accepted[own].any(), pinch_and_power[ti].slug
        best = np.flatnonzero(own & res.accepted)
        assert np.all(res.object_scale[best] >= 0.8 - 1e-6) and np.all(res.object_scale[best] <= 1.2 + 1e-6)
    assert np.all(res.selected <= res.accepted)
    assert np.all(np.abs(np.linalg.norm(res.object_quat, axis=1) - 1) < 1e-6)


def test_accepted_contacts_lie_on_the_object(result):
    res, objs = result
    kept = res.subset(res.accepted)
    pts = kept.contact_points_object()
    for i in range(len(kept)):
        obj = objs[kept.object_index[i]]
        m = kept.contact_mask[i]
        d = obj.signed_distance(pts[i][m], scale=kept.object_scale[i])
        assert np.abs(d).max() < 1e-3 + 1e-5


def test_root_pose_inverts_object_pose(result):
    res, _ = result
    kept = res.subset(res.accepted)
    root_pos, root_quat = kept.root_pose_in_object()
    R_root = quat_to_mat(root_quat)
    # hand-frame surface points -> object frame via the root pose == contact_points_object()
    via_root = np.einsum("nij,nkj->nki", R_root, kept.surface_points) + root_pos[:, None, :]
    np.testing.assert_allclose(via_root, kept.contact_points_object(), atol=1e-6)


def test_wrong_scale_range_rejects(allegro, pinch_and_power):
    # Same shapes as the fixture (2 templates x 2 spheres x 8 seeds): reuses its compilation.
    # Half-size spheres are still large enough to hold every template's contacts (so every pair is
    # optimised) but too small to match them at any scale in range.
    small = [sphere(0.5 * t.reference_object.size[0], f"small_{t.feix_id}") for t in pinch_and_power]
    res = A.align(allegro, pinch_and_power, small, n_seeds=8, seed=0, scale_range=(0.8, 1.2), config=CFG)
    assert {(0, 0), (1, 1)} <= set(zip(res.template_index.tolist(), res.object_index.tolist()))
    assert not res.accepted.any()
    assert res.contact_error.min() > 1e-3
    with pytest.raises(ConfigError):
        A.align(allegro, pinch_and_power, small, n_seeds=8, seed=0, scale_range=(1.2, 0.8), config=CFG)


def test_pairs_too_small_for_the_contacts_are_skipped(allegro, pinch_and_power):
    arrays = template_arrays(allegro, pinch_and_power)
    marble = sphere(0.008, "marble")
    pairs = A.compatible_pairs(arrays, [marble, sphere(0.04)], 1.2)
    # Templates load in file order (power sphere, tip pinch): the pinch fits on both spheres, the
    # power sphere's contacts span more than a marble.
    assert [t.feix_id for t in pinch_and_power] == [11, 24]
    assert {tuple(p) for p in pairs.tolist()} == {(0, 1), (1, 0), (1, 1)}
    res = A.align(allegro, pinch_and_power[:1], [marble], n_seeds=8, seed=0, config=CFG)
    assert len(res) == 0 and not res.selected.any()


def test_batched_equals_per_candidate(allegro, pinch_and_power):
    arrays = template_arrays(allegro, pinch_and_power)
    objs = [sphere(t.reference_object.size[0], f"ball_{t.feix_id}") for t in pinch_and_power]
    oa = PaddedObjects.from_objects(objs)
    rng = np.random.default_rng(3)
    pairs = np.array([[0, 0], [1, 1]], np.int64)
    R0, t0 = A.make_seeds(arrays, objs, pairs, 3, lambda t, o: rng, 1.0, 3)
    tidx = oidx = np.repeat([0, 1], 3)
    batched = A.optimise_candidates(arrays, oa, tidx, oidx, R0, t0, 0.8, 1.2, CFG)
    for i in (0, 4):
        one = A.optimise_candidates(arrays, oa, tidx[i:i + 1], oidx[i:i + 1], R0[i:i + 1], t0[i:i + 1], 0.8, 1.2, CFG)
        for key in ("t", "s", "contact_error", "normal_error", "penetration"):
            np.testing.assert_allclose(batched[key][i], one[key][0], atol=2e-5)


def test_fps_keeps_k_distinct_poses():
    rng = np.random.default_rng(0)
    centres = rng.normal(size=(5, 10)) * 10
    feats = np.repeat(centres, 20, axis=0) + rng.normal(size=(100, 10)) * 1e-3
    idx = A.farthest_point_indices(feats, 5)
    assert len(set(idx)) == 5
    assert sorted(set(idx // 20)) == [0, 1, 2, 3, 4]  # one per cluster
    assert len(A.farthest_point_indices(feats[:3], 5)) == 3
    q = mat_to_quat(axis_angle(rng.normal(size=(6, 3)), rng.uniform(0, 3, 6)))
    f = A.pose_features(rng.normal(size=(6, 3)), q, np.ones(6), np.ones(6))
    assert len(set(A.farthest_point_indices(f, 4))) == 4


def test_fps_never_keeps_coincident_poses_twice():
    # Seeds that converge to one pose must not become two candidates (they would be stored as
    # the same grasp twice), even with room for every row (k >= N).
    rng = np.random.default_rng(1)
    centres = rng.normal(size=(3, 10))
    feats = np.concatenate([centres, centres, centres[:1] + 1e-6])
    idx = A.farthest_point_indices(feats, 16)
    assert len(idx) == 3 and sorted(set(idx % 3)) == [0, 1, 2]
    assert len(A.farthest_point_indices(feats, 16, min_distance=0.0)) == 4  # exact copies only


def test_rotation_helpers_round_trip():
    rng = np.random.default_rng(1)
    R = axis_angle(rng.normal(size=(20, 3)), rng.uniform(-3, 3, 20))
    np.testing.assert_allclose(quat_to_mat(mat_to_quat(R)), R, atol=1e-9)
    u, v = rng.normal(size=(20, 3)), rng.normal(size=(20, 3))
    v[0] = -u[0]  # antiparallel case
    Rb = rotation_between(u, v)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", Rb, u / np.linalg.norm(u, axis=1, keepdims=True)),
                               v / np.linalg.norm(v, axis=1, keepdims=True), atol=1e-9)


def test_resampling_pass_adds_accepted_poses_only_where_the_first_pass_found_one(allegro, pinch_and_power):
    objs = [sphere(t.reference_object.size[0], f"ball_{t.feix_id}") for t in pinch_and_power]
    first = A.align(allegro, pinch_and_power, objs, n_seeds=8, seed=0, config=CFG)
    cfg = CFG.model_copy(update={"resample_seeds": 8})
    both = A.align(allegro, pinch_and_power, objs, n_seeds=8, seed=0, config=cfg)
    assert len(both) > len(first)
    assert both.accepted.sum() > first.accepted.sum()
    productive = set(zip(first.template_index[first.accepted].tolist(), first.object_index[first.accepted].tolist()))
    extra = slice(len(first), None)
    assert set(zip(both.template_index[extra].tolist(), both.object_index[extra].tolist())) <= productive
    # Capped to each template's best pair: one resampled pair per template at most.
    three = objs + [sphere(0.03, "other")]
    capped = A.align(allegro, pinch_and_power, three, n_seeds=8, seed=0,
                     config=cfg.model_copy(update={"resample_pairs": 1}))
    n_first = 8 * len(A.compatible_pairs(template_arrays(allegro, pinch_and_power), three, 1.2,
                                         slack=2 * cfg.max_contact_error))
    extra = slice(n_first, None)
    pairs = set(zip(capped.template_index[extra].tolist(), capped.object_index[extra].tolist()))
    assert 1 <= len(pairs) <= 2 and len({t for t, _ in pairs}) == len(pairs)


def test_capped_resampling_spreads_a_templates_pairs_over_object_categories():
    # Template 0 aligned most often on three bottles (objects 0-2), less on a box (3) and a ball
    # (4); template 1 only on bottles. Capped at 3 pairs a template, the best pairs overall are
    # three bottles; over categories, the best bottle, ball and box.
    counts = {(0, 0): 5, (0, 1): 4, (0, 2): 3, (0, 3): 1, (0, 4): 2, (1, 1): 2, (1, 2): 2}
    categories = ["bottle", "bottle", "bottle", "box", "ball"]
    assert A.resample_pair_choice(counts, 3) == {(0, 0), (0, 1), (0, 2), (1, 1), (1, 2)}
    assert A.resample_pair_choice(counts, 3, categories) == {(0, 0), (0, 4), (0, 3), (1, 1), (1, 2)}
    # Past one pair per category, the second best of each: the cap still holds.
    assert A.resample_pair_choice(counts, 4, categories) == {(0, 0), (0, 4), (0, 3), (0, 1), (1, 1), (1, 2)}


def test_retry_picks_the_closest_pairs_of_templates_that_found_nothing():
    # Template 0 aligned on object 1; template 1 never did: its two closest objects are retried.
    tidx = np.array([0, 0, 1, 1, 1, 1, 1, 1])
    oidx = np.array([0, 1, 0, 0, 1, 1, 2, 2])
    err = np.array([9, 0, 5e-3, 8e-3, 9e-3, 2e-2, 4e-3, 6e-3])
    accepted = np.array([False, True, False, False, False, False, False, False])
    cfg = A.AlignConfig(retry_seeds=4, retry_pairs=2)
    pairs = A._retry_pairs({"contact_error": err}, accepted, tidx, oidx, cfg)
    assert pairs.tolist() == [[1, 2], [1, 0]]
    assert len(A._retry_pairs({"contact_error": err}, accepted, tidx, oidx, A.AlignConfig())) == 0


def test_near_miss_pass_seeds_around_the_closest_poses_of_templates_that_found_nothing():
    # Template 0 aligned; template 1 came within 1.5x of every threshold twice (rows 3, 5) and
    # template 2 never came close: only template 1 is seeded, at the objects of its near misses.
    tidx = np.array([0, 0, 1, 1, 1, 1, 2, 2])
    oidx = np.array([0, 1, 0, 2, 1, 2, 0, 1])
    cfg = A.AlignConfig(near_miss_seeds=6)
    err = np.array([0, 0, 9, 1.2, 9, 1.4, 3, 4]) * cfg.max_contact_error
    rng = np.random.default_rng(0)
    out = {"contact_error": err, "normal_error": np.zeros(8), "penetration": np.zeros(8),
           "R": np.tile(np.eye(3), (8, 1, 1)), "t": np.zeros((8, 3))}
    accepted = np.array([True, False, False, False, False, False, False, False])
    R0, t0, tb, ob = A._near_miss_seeds(out, np.zeros(8), accepted, tidx, oidx, cfg, lambda t, o: rng)
    assert tb.tolist() == [1] * 6 and set(ob.tolist()) == {2}
    assert R0.shape == (6, 3, 3) and np.allclose(np.linalg.det(R0), 1.0) and t0.shape == (6, 3)
    assert A._near_miss_seeds(out, np.zeros(8), accepted | (tidx == 1), tidx, oidx, cfg, lambda t, o: rng) is None


def test_adam_optimizer_runs(allegro, pinch_and_power):
    objs = [sphere(pinch_and_power[0].reference_object.size[0])]
    cfg = A.AlignConfig(optimizer="adam", steps=30, batch_size=8, qp_iters=50)
    res = A.align(allegro, pinch_and_power[:1], objs, n_seeds=8, seed=0, config=cfg)
    assert np.isfinite(res.contact_error).all() and res.contact_error.min() < 5e-3


def test_padded_batches_compile_one_size(allegro, pinch_and_power):
    """``pad_batches`` (the GPU sizing) runs calls of any length in one compiled batch size and
    gives what the unpadded calls give."""
    arrays = template_arrays(allegro, pinch_and_power)
    objs = [sphere(t.reference_object.size[0], f"ball_{t.feix_id}") for t in pinch_and_power]
    oa = PaddedObjects.from_objects(objs)
    pairs = np.array([[0, 0], [1, 1]], np.int64)
    R0, t0 = A.make_seeds(arrays, objs, pairs, 3, lambda t, o: np.random.default_rng(3), 1.0, 3)
    tidx = oidx = np.repeat([0, 1], 3)
    padded = CFG.model_copy(update={"batch_size": 24, "pad_batches": True})
    before = A._optimise_chunk._cache_size()
    outs = [A.optimise_candidates(arrays, oa, tidx[:n], oidx[:n], R0[:n], t0[:n], 0.8, 1.2, padded) for n in (6, 2)]
    assert A._optimise_chunk._cache_size() == before + 1
    plain = A.optimise_candidates(arrays, oa, tidx, oidx, R0, t0, 0.8, 1.2, CFG.model_copy(update={"pad_batches": False}))
    for out, n in zip(outs, (6, 2)):
        assert len(out["t"]) == n
        for key in ("t", "s", "contact_error"):
            np.testing.assert_allclose(out[key], plain[key][:n], atol=2e-5)


def test_a_pairs_candidates_do_not_depend_on_the_other_templates_and_objects_in_the_job(
        allegro, pinch_and_power, result):
    """Seeds come from the pair's names, not from one stream shared by the job: the power sphere
    on its ball finds the same poses whether or not the pinch template and its ball are aligned
    alongside (reversed order, too)."""
    both, objs = result
    alone = A.align(allegro, pinch_and_power[:1], objs[:1], n_seeds=8, seed=0, scale_range=(0.8, 1.2), config=CFG)
    swapped = A.align(allegro, pinch_and_power[::-1], objs[::-1], n_seeds=8, seed=0, scale_range=(0.8, 1.2),
                      config=CFG)
    rows_both = (both.template_index == 0) & (both.object_index == 0)
    rows_swapped = (swapped.template_index == 1) & (swapped.object_index == 1)
    assert rows_both.sum() == len(alone) == rows_swapped.sum() == 8
    for key in ("object_quat", "object_pos", "object_scale", "contact_error"):
        np.testing.assert_allclose(getattr(both, key)[rows_both], getattr(alone, key), atol=1e-5)
        np.testing.assert_allclose(getattr(both, key)[rows_both], getattr(swapped, key)[rows_swapped], atol=1e-5)
    other_seed = A.align(allegro, pinch_and_power[:1], objs[:1], n_seeds=8, seed=1, scale_range=(0.8, 1.2), config=CFG)
    assert not np.allclose(other_seed.object_quat, alone.object_quat, atol=1e-3)  # a ball's pose is its spin
