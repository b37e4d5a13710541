"""LeRobot v3.0 datasets: parquet frames, one MP4 per camera, and ``meta/``.

The layout follows ``lerobot.datasets`` (codebase ``v3.0``; paths from its ``utils.py``)::

    meta/info.json                                  codebase_version, fps, features, paths, totals
    meta/stats.json                                 per-feature min/max/mean/std/count/quantiles
    meta/tasks.parquet                              task string (index) -> task_index
    meta/episodes/chunk-000/file-000.parquet        one row per episode: tasks, length, frame range,
                                                    data and video file indices, video time range, stats/...
    data/chunk-CCC/file-FFF.parquet                 frames: observation.state, observation.effort, action,
                                                    observation.tactile.<finger>, observation.depth.<camera>
                                                    (uint16 mm, when the episodes have depth), timestamp, indices
    videos/observation.images.<camera>/chunk-CCC/file-FFF.mp4

Each episode gets its own data file and video file (file index = episode index within a chunk of
1,000), which the format allows (LeRobot rolls to a new file by size) and which lets an export
stream episode by episode. Joint values are exported as stored: normalised to [-1, 1] by the
hand's bounds, which ``info.json`` carries under ``dexfactory.normalization``. A ``splits.json``
beside the episodes (``dexfactory split``) becomes ``info.json``'s ``splits`` (episode ranges,
``"train": "0:40"``), the episodes ordered split by split. Read it back with
``lerobot.datasets.lerobot_dataset.LeRobotDataset(repo_id, root=DIR)``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from dexfactory.data.export.common import EpisodeSet, ProgressFn, open_episode_set, staged_output, task_text
from dexfactory.data.export.video import DEFAULT_CODEC, encode_mp4

CODEBASE_VERSION = "v3.0"
CHUNKS_SIZE = 1000
CHUNK_FILE_PATTERN = "chunk-{chunk_index:03d}/file-{file_index:03d}"
DATA_PATH = "data/" + CHUNK_FILE_PATTERN + ".parquet"
VIDEO_PATH = "videos/{video_key}/" + CHUNK_FILE_PATTERN + ".mp4"
EPISODES_PATH = "meta/episodes/" + CHUNK_FILE_PATTERN + ".parquet"
QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)
IMAGE_STATS_FRAMES = 20  # frames sampled per episode for image statistics (LeRobot samples too)


def _features(es: EpisodeSet) -> dict:
    joints = list(es.bounds.joint_names)
    feats = {
        "observation.state": {"dtype": "float32", "shape": [es.dof], "names": joints},
        "observation.effort": {"dtype": "float32", "shape": [es.dof], "names": joints},
        "action": {"dtype": "float32", "shape": [es.dof], "names": joints},
    }
    for finger, (h, w) in es.tactile.items():
        feats[f"observation.tactile.{finger}"] = {"dtype": "uint8", "shape": [h, w], "names": ["height", "width"]}
    for cam, (h, w) in es.depth.items():  # lossless in parquet: MP4 would round the millimetres
        feats[f"observation.depth.{cam}"] = {"dtype": "uint16", "shape": [h, w], "names": ["height", "width"]}
    for cam, shape in es.cameras.items():
        feats[f"observation.images.{cam}"] = {"dtype": "video", "shape": list(shape),
                                              "names": ["height", "width", "channels"], "info": None}
    feats.update({
        "timestamp": {"dtype": "float32", "shape": [1], "names": None},
        "frame_index": {"dtype": "int64", "shape": [1], "names": None},
        "episode_index": {"dtype": "int64", "shape": [1], "names": None},
        "index": {"dtype": "int64", "shape": [1], "names": None},
        "task_index": {"dtype": "int64", "shape": [1], "names": None},
    })
    return feats


def _chunk_file(episode_index: int) -> tuple[int, int]:
    return episode_index // CHUNKS_SIZE, episode_index % CHUNKS_SIZE


def _stats(x: np.ndarray, axis, keepdims: bool) -> dict[str, np.ndarray]:
    x = np.asarray(x, np.float64)
    out = {"min": x.min(axis=axis, keepdims=keepdims), "max": x.max(axis=axis, keepdims=keepdims),
           "mean": x.mean(axis=axis, keepdims=keepdims), "std": x.std(axis=axis, keepdims=keepdims)}
    for q in QUANTILES:
        out[f"q{round(q * 100):02d}"] = np.quantile(x, q, axis=axis, keepdims=keepdims)
    n = x.shape[0] if axis in (0, (0,)) else int(np.prod([x.shape[a] for a in np.atleast_1d(axis)]))
    out["count"] = np.array([n])
    return out


def _image_stats(frames: np.ndarray) -> dict[str, np.ndarray]:
    # LeRobot's image stats: per channel, pixels in [0, 1], shape (3, 1, 1).
    idx = np.linspace(0, len(frames) - 1, min(IMAGE_STATS_FRAMES, len(frames))).round().astype(int)
    chw = np.moveaxis(frames[idx].astype(np.float64) / 255.0, -1, 1)  # (n, 3, H, W)
    s = _stats(chw, axis=(0, 2, 3), keepdims=True)
    s = {k: (v[0] if k != "count" else np.array([len(idx)])) for k, v in s.items()}
    return s


def _aggregate(per_episode: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """Pool per-episode stats: exact min/max/mean/std, count-weighted mean of the quantiles
    (LeRobot's ``aggregate_stats`` does the same)."""
    counts = np.array([float(s["count"][0]) for s in per_episode])
    w = counts / counts.sum()
    mean = sum(wi * s["mean"] for wi, s in zip(w, per_episode))
    var = sum(wi * (s["std"] ** 2 + (s["mean"] - mean) ** 2) for wi, s in zip(w, per_episode))
    out = {"min": np.min([s["min"] for s in per_episode], axis=0), "max": np.max([s["max"] for s in per_episode], axis=0),
           "mean": mean, "std": np.sqrt(var), "count": np.array([int(counts.sum())])}
    for k in per_episode[0]:
        if k.startswith("q"):
            out[k] = sum(wi * s[k] for wi, s in zip(w, per_episode))
    return out


def _tolist(stats: dict) -> dict:
    return {k: np.asarray(v).tolist() for k, v in stats.items()}


def export_lerobot(episodes_dir: str | Path, out: str | Path, *, repo_id: str | None = None,
                   codec: str = DEFAULT_CODEC, overwrite: bool = False, progress: ProgressFn | None = None) -> Path:
    """Export an episode directory as a LeRobot v3.0 dataset.

    Args:
        episodes_dir: directory of episode HDF5 files with their ``normalization.json``.
        out: the dataset root to create (written in a staging directory, renamed when complete).
        repo_id: the dataset's name in its metadata (default ``dexfactory/<directory name>``).
        codec: the MP4 encoder (``libx264``; ``libsvtav1`` is LeRobot's own default).
        overwrite: replace an existing ``out`` once the new export is complete.
        progress: called with 1 after each episode.

    Returns:
        ``out``.
    """
    import pyarrow as pa  # noqa: PLC0415  (optional extra)
    import pyarrow.parquet as pq  # noqa: PLC0415

    es = open_episode_set(episodes_dir)
    out = Path(out)
    feats = _features(es)
    video_keys = [f"observation.images.{c}" for c in es.cameras]
    tasks: dict[str, int] = {}
    ep_rows: list[dict] = []
    ep_stats: list[dict[str, dict]] = []
    frame0 = 0
    with staged_output(out, overwrite=overwrite) as root:
        for ei, ep in enumerate(es):
            T = len(ep.timestamps)
            task = task_text(ep.metadata)
            ti = tasks.setdefault(task, len(tasks))
            chunk, file = _chunk_file(ei)
            cols = {
                "observation.state": ep.joint_positions, "observation.effort": ep.joint_torques, "action": ep.actions,
                **{f"observation.tactile.{f}": ep.tactile[f] for f in es.tactile},
                **{f"observation.depth.{c}": ep.depth[c] for c in es.depth},
            }
            arrays = {}
            for key, v in cols.items():
                v = np.asarray(v)
                flat = pa.array(v.reshape(-1).astype(feats[key]["dtype"]))
                for n in reversed(v.shape[1:]):
                    flat = pa.FixedSizeListArray.from_arrays(flat, n)
                arrays[key] = flat
            t = (np.arange(T) / es.fps).astype(np.float32)  # on the exact grid the videos are timed by
            arrays.update({
                "timestamp": pa.array(t), "frame_index": pa.array(np.arange(T, dtype=np.int64)),
                "episode_index": pa.array(np.full(T, ei, np.int64)),
                "index": pa.array(np.arange(frame0, frame0 + T, dtype=np.int64)),
                "task_index": pa.array(np.full(T, ti, np.int64)),
            })
            path = root / DATA_PATH.format(chunk_index=chunk, file_index=file)
            path.parent.mkdir(parents=True, exist_ok=True)
            pq.write_table(pa.table(arrays), path, compression="snappy")

            stats = {k: _stats(np.asarray(cols[k]), 0, np.asarray(cols[k]).ndim == 1) for k in cols}
            stats["timestamp"] = _stats(t[:, None], 0, False)
            stats["frame_index"] = _stats(np.arange(T)[:, None], 0, False)
            stats["episode_index"] = _stats(np.full((T, 1), ei), 0, False)
            stats["index"] = _stats(np.arange(frame0, frame0 + T)[:, None], 0, False)
            stats["task_index"] = _stats(np.full((T, 1), ti), 0, False)
            row = {"episode_index": ei, "tasks": [task], "length": T,
                   "data/chunk_index": chunk, "data/file_index": file,
                   "dataset_from_index": frame0, "dataset_to_index": frame0 + T}
            for cam, key in zip(es.cameras, video_keys):
                info = encode_mp4(ep.images[cam], root / VIDEO_PATH.format(video_key=key, chunk_index=chunk, file_index=file),
                                  es.fps, codec=codec)
                info.pop("frames")
                if feats[key]["info"] is None:
                    feats[key]["info"] = info
                row.update({f"videos/{key}/chunk_index": chunk, f"videos/{key}/file_index": file,
                            f"videos/{key}/from_timestamp": 0.0, f"videos/{key}/to_timestamp": T / es.fps})
                stats[key] = _image_stats(ep.images[cam])
            meta = ep.metadata
            row.update({"split": es.splits[ei] if es.splits else "train", "grasp_type": int(meta.get("grasp_type", -1)), "object_id": str(meta.get("object_id", "")),
                        "object_category": str(meta.get("object_category", "")),
                        "operator_id": str(meta.get("operator_id", "")), "source": str(meta.get("source", "")),
                        "success": bool(meta.get("success", False)), "source_file": ep.path.name,
                        "meta/episodes/chunk_index": 0, "meta/episodes/file_index": 0})
            for key, s in stats.items():
                for name, v in s.items():
                    row[f"stats/{key}/{name}"] = np.asarray(v).tolist()
            ep_rows.append(row)
            ep_stats.append(stats)
            frame0 += T
            if progress:
                progress(1)

        (root / "meta/episodes/chunk-000").mkdir(parents=True, exist_ok=True)
        pq.write_table(pa.Table.from_pylist(ep_rows), root / EPISODES_PATH.format(chunk_index=0, file_index=0))
        _write_tasks(root / "meta/tasks.parquet", tasks)
        stats = {k: _tolist(_aggregate([s[k] for s in ep_stats])) for k in ep_stats[0]}
        (root / "meta/stats.json").write_text(json.dumps(stats, indent=2))
        info = {
            "codebase_version": CODEBASE_VERSION, "robot_type": es.bounds.hand,
            "total_episodes": len(ep_rows), "total_frames": frame0, "total_tasks": len(tasks),
            "chunks_size": CHUNKS_SIZE, "data_files_size_in_mb": 100, "video_files_size_in_mb": 200,
            "fps": es.fps, "splits": {k: f"{a}:{b}" for k, (a, b) in es.split_ranges().items()},
            "data_path": DATA_PATH, "video_path": VIDEO_PATH if video_keys else None,
            "features": feats,
            "dexfactory": {"repo_id": repo_id or f"dexfactory/{Path(episodes_dir).resolve().name}",
                           "source_dir": str(Path(episodes_dir).resolve()), "normalization": es.bounds.to_json(),
                           "joint_values": "normalised to [-1, 1] by normalization.lower/upper"},
        }
        (root / "meta/info.json").write_text(json.dumps(info, indent=4))
    return out


def _write_tasks(path: Path, tasks: dict[str, int]) -> None:
    import pandas as pd  # noqa: PLC0415  (LeRobot reads tasks with pandas: task strings are the index)

    pd.DataFrame({"task_index": list(tasks.values())}, index=pd.Index(list(tasks), name=None)).to_parquet(path)
