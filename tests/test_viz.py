"""Episode videos (MP4 read back with PyAV) and grasp pictures (PNG rendered headless)."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from dexfactory.data.episodes import EpisodeData, NormBounds, write_episode
from dexfactory.data.shards import GRASP_COLUMNS, STRING, write_shard


def test_episode_video_has_one_frame_per_step(tmp_path, leap):
    pytest.importorskip("av")
    from dexfactory.data.export.video import read_mp4
    from dexfactory.viz.episode import write_episode_video

    bounds = NormBounds.from_hand(leap)
    T, rng = 14, np.random.default_rng(0)
    q = bounds.lower + (bounds.upper - bounds.lower) * rng.uniform(0.2, 0.8, (T, 16))
    data = EpisodeData(np.arange(T) / 20, q, np.zeros_like(q), q, {
        "grasp_type": 2, "object_id": "mug", "object_category": "mug", "success": True, "operator_id": "sim", "source": "sim", "practice": False},
        images={"overview": rng.integers(0, 255, (T, 48, 64, 3), dtype=np.uint8),
                "wrist": rng.integers(0, 255, (T, 60, 80, 3), dtype=np.uint8)},
        tactile={f: rng.integers(0, 255, (T, 12, 16), dtype=np.uint8) for f in ("thumb", "index", "middle")},
        depth={"overview": rng.integers(300, 900, (T, 48, 64), dtype=np.uint16)})
    path = write_episode(tmp_path / "ep.h5", data, bounds)
    info = write_episode_video(path, tmp_path / "ep.mp4")
    frames = read_mp4(tmp_path / "ep.mp4")
    assert len(frames) == T == info["frames"] and info["video.fps"] == 20
    assert frames.shape[1:] == (info["video.height"], info["video.width"], 3)
    assert info["video.width"] >= 640 and frames.std() > 10
    # The cursor moves: the plot rows differ between the first and the last frame.
    assert np.abs(frames[0, -200:].astype(int) - frames[-1, -200:]).sum() > 0
    assert not list(tmp_path.glob("*.partial*"))


def example_shard(path, hand="allegro"):
    """A shard of the bundled example grasps, every record column present."""
    from dexfactory.validate.grasp_files import load_grasp_file, resolve_grasp_file

    g = [g for g in load_grasp_file(resolve_grasp_file("examples")) if g.hand == hand][0]
    n = len(g)
    cols = {}
    for name, (dtype, rank) in GRASP_COLUMNS.items():
        shape = (n,) + {0: (), 1: (6,), 3: (4, 2, 2)}[rank]
        cols[name] = np.array([""] * n, dtype=object) if dtype == STRING else np.zeros(shape, dtype=dtype)
    for k in ("root_pos", "root_quat", "pregrasp_q", "grasp_q", "squeeze_q", "object_scale"):
        cols[k] = np.asarray(getattr(g.grasps, k), np.float32)
    cols.update(hand=np.array([g.hand] * n, dtype=object), object_id=np.array([g.object] * n, dtype=object),
                grasp_type=np.array([t or 11 for t in g.grasp_type], np.int16),
                success=np.array([bool(e) for e in g.expected_success]))
    write_shard(path, cols)
    return path


def test_grasp_png_shows_hand_and_object(tmp_path):
    from dexfactory.viz.grasp import write_grasp_png

    shard = example_shard(tmp_path / "grasps-00000.h5")
    out = write_grasp_png(shard, 1, tmp_path / "g.png")
    img = np.asarray(Image.open(out).convert("RGB")).astype(int)
    assert img.shape == (400 + 24, 3 * 400, 3)  # three 400 px views under a caption line
    body = img[24:]
    lit = (body.sum(-1) > 60).mean()  # hand and object against the dark background
    yellow = ((body[..., 0] > 150) & (body[..., 1] > 150) & (body[..., 2] < 110)).mean()  # the tennis ball
    assert 0.05 < lit < 0.9 and yellow > 0.005, (lit, yellow)


def test_grasp_index_out_of_range_is_a_data_error(tmp_path):
    from dexfactory.errors import DataError
    from dexfactory.viz.grasp import grasp_image

    shard = example_shard(tmp_path / "grasps-00000.h5")
    with pytest.raises(DataError, match="out of range"):
        grasp_image(shard, 99)
