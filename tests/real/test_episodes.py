"""Episode HDF5: layout of DESIGN.md, normalisation sidecar, schema check, crash safety."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest

from dexfactory.data.episodes import (
    EpisodeData, EpisodeWriter, NormBounds, check_episode, list_episodes, list_incomplete, read_episode,
    read_sidecar, validate_episode, write_episode,
)
from dexfactory.errors import DataError

META = {"grasp_type": 3, "object_id": "mug", "object_category": "mug", "success": True, "operator_id": "op", "source": "sim", "practice": False}


def make_data(bounds: NormBounds, T=12, real=False) -> EpisodeData:
    rng = np.random.default_rng(0)
    q = rng.uniform(bounds.lower, bounds.upper, (T, len(bounds.joint_names)))
    meta = dict(META, source="real" if real else "sim")
    return EpisodeData(
        timestamps=np.arange(T) / 20.0, joint_positions=q, joint_torques=np.zeros_like(q), actions=q,
        metadata=meta, images={"overview": np.zeros((T, 6, 8, 3), np.uint8)},
        tactile={"thumb": np.zeros((T, 4, 5), np.uint8)},
        human_keypoints=np.zeros((T, 25, 3)) if real else None, residual_mm=np.ones(T) if real else None)


def test_roundtrip_layout_and_normalisation(tmp_path, leap):
    bounds = NormBounds.from_hand(leap)
    data = make_data(bounds, real=True)
    path = write_episode(tmp_path / "ep-0.h5", data, bounds)
    assert check_episode(path) == []
    with h5py.File(path) as f:
        for key in ("observations/images/overview", "observations/joint_positions", "observations/joint_torques",
                    "observations/tactile/thumb", "actions", "metadata", "human/keypoints", "retarget/residual_mm"):
            assert key in f, key
        assert f["observations/joint_positions"].dtype == np.float32
        assert f["observations/images/overview"].dtype == np.uint8
        jp = f["observations/joint_positions"][()]
    assert jp.min() >= -1 and jp.max() <= 1
    side = read_sidecar(tmp_path)
    assert side.joint_names == leap.joint_names
    np.testing.assert_allclose(side.denormalize(jp), data.joint_positions, atol=1e-5)
    ep = read_episode(path)
    assert ep.metadata["object_id"] == "mug" and ep.metadata["n_steps"] == 12
    assert json.loads((tmp_path / "normalization.json").read_text())["range"] == [-1.0, 1.0]


def test_schema_check_names_the_problems(tmp_path, leap):
    bounds = NormBounds.from_hand(leap)
    path = write_episode(tmp_path / "ep.h5", make_data(bounds, real=True), bounds)
    with h5py.File(path, "a") as f:
        del f["retarget/residual_mm"]
        f["actions"][0] = 5.0                     # not normalised
    problems = check_episode(path)
    assert any("residual" in p for p in problems) and any("[-1, 1]" in p for p in problems)
    with pytest.raises(DataError, match="not a valid episode"):
        validate_episode(path)


def test_metadata_is_required(tmp_path, leap):
    bounds = NormBounds.from_hand(leap)
    data = make_data(bounds)
    del data.metadata["operator_id"]
    with pytest.raises(DataError, match="operator_id"):
        write_episode(tmp_path / "ep.h5", data, bounds)
    assert list_episodes(tmp_path) == []


def test_interrupted_writer_leaves_only_a_marked_partial(tmp_path, leap):
    bounds = NormBounds.from_hand(leap)
    with pytest.raises(KeyboardInterrupt):
        with EpisodeWriter(tmp_path / "ep-9.h5", bounds, META) as w:
            w.append_raw("joint_states/position", np.arange(3) / 100, np.zeros((3, 16)))
            raise KeyboardInterrupt
    assert list_episodes(tmp_path) == []
    (partial,) = list_incomplete(tmp_path)
    with h5py.File(partial) as f:
        assert not f.attrs["complete"] and "KeyboardInterrupt" in f.attrs["abort_reason"]
        assert f["raw/joint_states/position/values"].shape == (3, 16)
    assert "interrupted" in check_episode(partial)[0]


def test_sidecar_refuses_other_bounds(tmp_path, leap, allegro):
    write_episode(tmp_path / "a.h5", make_data(NormBounds.from_hand(leap)), NormBounds.from_hand(leap))
    with pytest.raises(DataError, match="different normalisation bounds"):
        write_episode(tmp_path / "b.h5", make_data(NormBounds.from_hand(allegro)), NormBounds.from_hand(allegro))
