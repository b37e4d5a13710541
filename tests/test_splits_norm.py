"""Stratified splits + manifest, and the exact normalisation round trip (hypothesis)."""

from __future__ import annotations

import json
from collections import Counter

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dexfactory.data.episodes import NORM_STEP, NormBounds, read_sidecar, write_sidecar
from dexfactory.data.splits import (
    grasp_keys, read_split_manifest, split_directory, stratified_split, write_split_manifest,
)
from dexfactory.errors import DataError


def _keys():
    # 3 types x 2 categories x 2 operators, uneven counts; one stratum of 2 (too small for all splits).
    keys = []
    rng = np.random.default_rng(1)
    for t in (3, 11, 14):
        for c in ("mug", "ball"):
            for op in ("alice", "bob"):
                keys += [(t, c, op)] * int(rng.integers(10, 40))
    keys += [(33, "box", "alice")] * 2
    return keys


def test_every_stratum_in_every_split_with_80_10_10_shares():
    keys = _keys()
    splits = stratified_split(keys, seed=0)
    assert splits.shape == (len(keys),) and set(splits) == {"train", "val", "test"}
    per = Counter(zip(map(tuple, keys), splits))
    for key in set(keys):
        n = keys.count(key)
        got = {s: per[(key, s)] for s in ("train", "val", "test")}
        if n >= 3:
            assert min(got.values()) >= 1, (key, got)
            assert abs(got["train"] - 0.8 * n) <= 1 and abs(got["val"] - 0.1 * n) <= 1, (key, got)
        else:
            assert got["train"] == n
    total = Counter(splits)
    assert abs(total["train"] / len(keys) - 0.8) < 0.03


def test_split_is_deterministic_and_strata_independent():
    keys = _keys()
    a, b, c = stratified_split(keys, seed=0), stratified_split(keys, seed=0), stratified_split(keys, seed=1)
    assert (a == b).all() and (a != c).any()
    # Adding items of a new stratum leaves every other item where it was.
    more = stratified_split(keys + [(1, "new", "carol")] * 7, seed=0)
    assert (more[: len(keys)] == a).all()


def test_bad_fractions_are_one_clear_error():
    with pytest.raises(DataError, match="summing to 1"):
        stratified_split([(1,)] * 5, fractions=(0.5, 0.1, 0.1))


def test_manifest_roundtrip(tmp_path):
    keys = _keys()
    ids = [f"ep-{i:04d}.h5" for i in range(len(keys))]
    splits = stratified_split(keys, seed=3)
    path = write_split_manifest(tmp_path, ids, splits, keys=keys, seed=3)
    assert path.name == "splits.json" and not list(tmp_path.glob("*.partial"))
    m = read_split_manifest(path)
    assert m.seed == 3 and sorted(m.ids("train") + m.ids("val") + m.ids("test")) == ids
    assert m.split_of(ids[5]) == splits[5]
    doc = json.loads(path.read_text())
    assert sum(s["val"] for s in doc["strata"]) == doc["counts"]["val"] == (splits == "val").sum()
    with pytest.raises(DataError, match="not unique"):
        write_split_manifest(tmp_path / "x.json", ["a", "a"], ["train", "val"])
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(DataError, match="not a dexfactory split manifest"):
        read_split_manifest(tmp_path / "bad.json")


def test_split_over_grasp_shard_rows(tmp_path):
    from example_job import write_example_job

    job = write_example_job(tmp_path / "job")
    ids, keys = grasp_keys(job)
    assert len(ids) == 10 and ids[0] == "grasps-00000.h5:0"
    assert all(k[2] == "sim" for k in keys) and {k[0] for k in keys} == {3, 11, 14}
    m = read_split_manifest(split_directory(job, seed=0))
    assert sorted(m.assignment()) == sorted(ids)
    assert m.source.startswith("grasps:")


# --------------------------------------------------------------------------- normalisation

def _bounds(lo, width):
    lo = np.asarray(lo)
    return NormBounds("h", tuple(f"j{i}" for i in range(len(lo))), lo, lo + np.asarray(width))


bounds_st = st.integers(1, 4).flatmap(lambda d: st.tuples(
    st.lists(st.floats(-3.0, 3.0), min_size=d, max_size=d), st.lists(st.floats(1e-3, 6.0), min_size=d, max_size=d)))


@settings(max_examples=200, deadline=None)
@given(bounds_st, st.data())
def test_normalize_denormalize_is_exact_on_stored_values(b, data):
    bounds = _bounds(*b)
    d = len(bounds.joint_names)
    k = np.array(data.draw(st.lists(st.integers(-(2**24), 2**24), min_size=d, max_size=d)))
    x = (k * NORM_STEP).astype(np.float32)                      # any value normalize can store
    assert np.array_equal(bounds.normalize(bounds.denormalize(x)), x)


@settings(max_examples=200, deadline=None)
@given(bounds_st, st.data())
def test_denormalize_normalize_is_within_the_documented_bound(b, data):
    bounds = _bounds(*b)
    d = len(bounds.joint_names)
    u = np.array(data.draw(st.lists(st.floats(0.0, 1.0), min_size=d, max_size=d)))
    q = bounds.lower + u * (bounds.upper - bounds.lower)
    x = bounds.normalize(q)
    assert x.dtype == np.float32 and np.all(np.abs(x) <= 1.0)
    err = np.abs(bounds.denormalize(x) - q)
    assert np.all(err <= (bounds.upper - bounds.lower) * NORM_STEP / 4 + 1e-12 * (1 + np.abs(q)))


def test_sidecar_roundtrip_is_bit_exact_and_clips(tmp_path, allegro):
    bounds = NormBounds.from_hand(allegro)
    write_sidecar(tmp_path, bounds)
    back = read_sidecar(tmp_path)
    assert np.array_equal(back.lower, bounds.lower) and np.array_equal(back.upper, bounds.upper)
    assert back.joint_names == allegro.joint_names
    assert np.array_equal(bounds.normalize(bounds.upper + 0.1), np.ones(allegro.dof, np.float32))
    with pytest.raises(DataError, match="expected"):
        bounds.normalize(np.zeros(3))
