"""Training loaders: episode windows (Diffusion Policy / ACT style) and grasp rows, as NumPy batches.

Episodes. Sample ``(e, t)`` is step ``t`` of episode ``e`` (every step of every episode is a
sample). Its observation window is steps ``t - obs_horizon + 1 .. t`` and its action chunk
steps ``t .. t + action_horizon - 1``; steps before the start repeat the first step and steps
past the end repeat the last one (the Diffusion Policy padding), flagged in ``obs_is_pad`` /
``action_is_pad`` so a loss can mask them. A batch from :func:`iterate_batches` holds, with
B = batch size, To = obs_horizon, Ta = action_horizon::

    joint_positions   float32 (B, To, dof)        normalised [-1, 1] (sidecar bounds)
    joint_torques     float32 (B, To, dof)        N·m
    images/<camera>   uint8   (B, To, H, W, 3)    for each camera asked for
    depth/<camera>    uint16  (B, To, H, W)       mm, when depth=True and recorded
    tactile/<finger>  uint8   (B, To, h, w)       when tactile=True
    actions           float32 (B, Ta, dof)        normalised target joint positions
    obs_is_pad        bool    (B, To)
    action_is_pad     bool    (B, Ta)
    episode_index     int64   (B,)                index into dataset.episodes
    t                 int64   (B,)                step of the sample
    grasp_type        int64   (B,)                Feix id (the conditioning label)

Grasp shards. :class:`GraspDataset` has one sample per grasp row; a batch holds each kept
column with a leading B axis (e.g. ``grasp_q`` float32 (B, dof), ``grasp_type`` (B,)), joint
columns normalised when bounds are given.

Low-dimensional arrays are read into memory when a dataset is made; image, depth and tactile
frames are read per sample from the (frame-chunked) HDF5 files, each process opening its own
handles, so the datasets also work under a PyTorch ``DataLoader`` with worker processes
(:func:`torch_dataset` wraps one with tensor outputs; needs the ``torch`` extra).
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from dexfactory.data.episodes import NormBounds, check_episode, list_episodes, read_metadata, read_sidecar
from dexfactory.errors import DataError

JOINT_COLUMNS = ("pregrasp_q", "grasp_q", "squeeze_q")


@dataclass
class _Episode:
    path: Path
    length: int
    joint_positions: np.ndarray
    joint_torques: np.ndarray
    actions: np.ndarray
    grasp_type: int
    metadata: dict


class EpisodeDataset:
    """Windows of episode files (sim, real or both) for policy training; ``ds[i]`` is one sample dict.

    Args:
      directories: episode directories; their sidecars must share one joint order.
      obs_horizon: observation steps per sample (To).
      action_horizon: action steps per sample (Ta).
      cameras: cameras to load (None: every camera of the first episode; ``[]``: none).
      depth: load depth images of those cameras.
      tactile: load tactile frames.
      split: keep only episodes of this split of each directory's ``splits.json``.
      check: run the schema check on every file first (one :class:`DataError` naming file and path).
    """

    def __init__(self, directories: str | Path | Sequence[str | Path], *, obs_horizon: int = 2,
                 action_horizon: int = 16, cameras: Sequence[str] | None = None, depth: bool = False,
                 tactile: bool = True, split: str | None = None, check: bool = True):
        if obs_horizon < 1 or action_horizon < 1:
            raise DataError(f"obs_horizon ({obs_horizon}) and action_horizon ({action_horizon}) must be >= 1")
        dirs = [Path(directories)] if isinstance(directories, (str, Path)) else [Path(d) for d in directories]
        self.obs_horizon, self.action_horizon = obs_horizon, action_horizon
        self.depth, self.tactile = depth, tactile
        self.bounds: NormBounds | None = None
        self.episodes: list[_Episode] = []
        first_sidecar = None
        for d in dirs:
            bounds = read_sidecar(d)
            if self.bounds is None:
                self.bounds, first_sidecar = bounds, d / "normalization.json"
            elif bounds.joint_names != self.bounds.joint_names:
                raise DataError(f"{d / 'normalization.json'}: joint_names order {list(bounds.joint_names)} differs from "
                                f"{first_sidecar}'s {list(self.bounds.joint_names)}; these episode sets cannot be "
                                "loaded together")
            files = list_episodes(d)
            if split is not None:
                from dexfactory.data.splits import read_split_manifest  # noqa: PLC0415

                keep = set(read_split_manifest(d).ids(split))
                files = [p for p in files if p.name in keep]
            for p in files:
                self.episodes.append(self._load(p, bounds, check))
        if not self.episodes:
            raise DataError(f"{', '.join(map(str, dirs))}: no episodes" + (f" in split {split!r}" if split else ""))
        with h5py.File(self.episodes[0].path, "r") as f:
            have = list(f["observations/images"])
            self.fingers = list(f["observations/tactile"]) if tactile else []
        self.cameras = have if cameras is None else list(cameras)
        self._lengths = np.array([e.length for e in self.episodes])
        self._starts = np.concatenate([[0], np.cumsum(self._lengths)])
        # low-dimensional arrays of all episodes end to end: a batch is one gather per array
        self._low = {k: np.concatenate([getattr(e, k) for e in self.episodes])
                     for k in ("joint_positions", "joint_torques", "actions")}
        self._types = np.array([e.grasp_type for e in self.episodes], np.int64)
        self._files: dict[tuple[int, int], h5py.File] = {}

    @staticmethod
    def _load(path: Path, bounds: NormBounds, check: bool) -> _Episode:
        if check:
            problems = check_episode(path, bounds)
            if problems:
                raise DataError(f"{path}: not a valid episode: " + "; ".join(problems))
        with h5py.File(path, "r") as f:
            meta = read_metadata(path)
            return _Episode(path, int(f["timestamps"].shape[0]), f["observations/joint_positions"][()],
                            f["observations/joint_torques"][()], f["actions"][()], int(meta.get("grasp_type", -1)), meta)

    def __len__(self) -> int:
        return int(self._starts[-1])

    def locate(self, i: int) -> tuple[int, int]:
        """``(episode index, step)`` of sample ``i``."""
        if not 0 <= i < len(self):
            raise IndexError(f"sample {i} of {len(self)}")
        e = int(np.searchsorted(self._starts, i, side="right") - 1)
        return e, int(i - self._starts[e])

    def _file(self, e: int) -> h5py.File:
        key = (os.getpid(), e)  # h5py handles must not cross a fork: one set per process
        f = self._files.get(key)
        if f is None:
            if len(self._files) > 64:
                for old in self._files.values():
                    old.close()
                self._files.clear()
            f = self._files[key] = h5py.File(self.episodes[e].path, "r")
        return f

    def batch(self, index) -> dict[str, np.ndarray]:
        """Samples ``index`` stacked (shapes: module docstring); low-dim windows in one gather each."""
        index = np.asarray(index, dtype=np.int64).reshape(-1)
        if index.size and (index.min() < 0 or index.max() >= len(self)):
            raise IndexError(f"samples {index.min()}..{index.max()} of {len(self)}")
        e = np.searchsorted(self._starts, index, side="right") - 1
        t = index - self._starts[e]
        last = (self._lengths[e] - 1)[:, None]
        obs = t[:, None] + np.arange(1 - self.obs_horizon, 1)[None]
        act = t[:, None] + np.arange(self.action_horizon)[None]
        obs_rows = self._starts[e][:, None] + np.clip(obs, 0, last)
        act_rows = self._starts[e][:, None] + np.minimum(act, last)
        out = {
            "joint_positions": self._low["joint_positions"][obs_rows],
            "joint_torques": self._low["joint_torques"][obs_rows],
            "actions": self._low["actions"][act_rows],
            "obs_is_pad": obs < 0, "action_is_pad": act > last,
            "episode_index": e, "t": t, "grasp_type": self._types[e],
        }
        if self.cameras or self.fingers:
            frames: dict[str, list] = {}
            for b in range(len(index)):
                for k, v in self._frames(int(e[b]), obs_rows[b] - self._starts[e[b]]).items():
                    frames.setdefault(k, []).append(v)
            out.update({k: np.stack(v) for k, v in frames.items()})
        return out

    def _frames(self, e: int, steps: np.ndarray) -> dict[str, np.ndarray]:
        """Image / depth / tactile frames of episode ``e`` at ``steps`` (non-decreasing, contiguous)."""
        f = self._file(e)
        lo, hi = int(steps[0]), int(steps[-1]) + 1
        rel = steps - lo  # one contiguous slice read per stream (h5py point selections are slow)
        out = {}
        for cam in self.cameras:
            out[f"images/{cam}"] = f[f"observations/images/{cam}"][lo:hi][rel]
            if self.depth and f"observations/depth/{cam}" in f:
                out[f"depth/{cam}"] = f[f"observations/depth/{cam}"][lo:hi][rel]
        for finger in self.fingers:
            out[f"tactile/{finger}"] = f[f"observations/tactile/{finger}"][lo:hi][rel]
        return out

    def __getitem__(self, i: int) -> dict[str, np.ndarray]:
        return {k: v[0] for k, v in self.batch([int(i)]).items()}

    def close(self) -> None:
        for f in self._files.values():
            f.close()
        self._files.clear()


class GraspDataset:
    """Grasp rows of a synthesis job or shard; ``ds[i]`` is one row's dict of columns.

    Args:
      path: job directory or ``grasps-*.h5``.
      columns: columns to keep (default: the hand pose and joint columns, type, category, success).
      success: keep rows with this nominal label (None: all).
      bounds: normalise the joint columns (pregrasp/grasp/squeeze q) to [-1, 1] with these.
      split: keep rows of this split of the job's ``splits.json`` (ids ``<shard>:<row>``).
    """

    DEFAULT_COLUMNS = ("root_pos", "root_quat", "pregrasp_q", "grasp_q", "squeeze_q", "object_scale", "grasp_type",
                       "object_category", "success")

    def __init__(self, path: str | Path, *, columns: Sequence[str] | None = None, success: bool | None = True,
                 bounds: NormBounds | None = None, split: str | None = None):
        from dexfactory.data.shards import load_manifest, read_shard  # noqa: PLC0415

        path = Path(path)
        keep = tuple(columns or self.DEFAULT_COLUMNS)
        files = [path / s["file"] for s in load_manifest(path)["shards"] if s["file"]] if path.is_dir() else [path]
        wanted = None
        if split is not None:
            from dexfactory.data.splits import read_split_manifest  # noqa: PLC0415

            wanted = set(read_split_manifest(path if path.is_dir() else path.parent).ids(split))
        parts: dict[str, list] = {k: [] for k in keep}
        self.ids: list[str] = []
        for f in files:
            cols, _ = read_shard(f)
            missing = [k for k in keep if k not in cols]
            if missing:
                raise DataError(f"{f}: grasp shard lacks columns {missing}")
            rows = np.arange(len(cols["grasp_type"]))
            if success is not None:
                rows = rows[cols["success"].astype(bool) == success]
            if wanted is not None:
                rows = np.array([r for r in rows if f"{f.name}:{r}" in wanted], dtype=int)
            for k in keep:
                parts[k].append(cols[k][rows])
            self.ids += [f"{f.name}:{r}" for r in rows]
        self.columns = {k: np.concatenate(v) for k, v in parts.items()}
        if bounds is not None:
            for k in JOINT_COLUMNS:
                if k in self.columns:
                    self.columns[k] = bounds.normalize(self.columns[k])
        self.bounds = bounds

    def __len__(self) -> int:
        return len(self.ids)

    def __getitem__(self, i: int) -> dict[str, np.ndarray]:
        return {k: v[i] for k, v in self.columns.items()}

    def batch(self, index: np.ndarray) -> dict[str, np.ndarray]:
        """Rows ``index`` of every kept column at once (faster than stacking samples)."""
        return {k: v[index] for k, v in self.columns.items()}


def iterate_batches(dataset, batch_size: int, *, shuffle: bool = True, seed: int = 0, drop_last: bool = False,
                    epochs: int = 1, as_jax: bool = False) -> Iterator[dict[str, np.ndarray]]:
    """Batches of ``dataset`` samples stacked along a new leading axis (shapes: module docstring).

    Args:
      dataset: an :class:`EpisodeDataset` or :class:`GraspDataset` (anything with ``len`` and ``[i]``).
      batch_size: samples per batch (B).
      shuffle: a new permutation each epoch, from ``seed`` (same seed, same batches).
      seed: shuffle seed.
      drop_last: drop a last batch smaller than B.
      epochs: passes over the data.
      as_jax: put each array on JAX's default device (``jax.device_put``).

    Returns:
      An iterator of ``{name: array}`` batches.
    """
    if batch_size < 1:
        raise DataError(f"batch_size {batch_size} must be >= 1")
    rng = np.random.default_rng(seed)
    n = len(dataset)
    put = None
    if as_jax:
        import jax  # noqa: PLC0415

        put = jax.device_put
    for _ in range(epochs):
        order = rng.permutation(n) if shuffle else np.arange(n)
        for start in range(0, n, batch_size):
            index = order[start : start + batch_size]
            if drop_last and len(index) < batch_size:
                break
            if hasattr(dataset, "batch"):
                batch = dataset.batch(index)
            else:
                samples = [dataset[int(i)] for i in index]
                batch = {k: np.stack([s[k] for s in samples]) for k in samples[0]}
            yield {k: put(v) for k, v in batch.items()} if put else batch


class TorchDataset:
    """Map-style dataset for ``torch.utils.data.DataLoader``: samples of ``inner`` as tensors.

    A plain class rather than a ``torch.utils.data.Dataset`` subclass, so this module imports
    without torch and the object pickles to spawned DataLoader workers (the DataLoader needs only
    ``len`` and ``[i]``). String fields are dropped (collate cannot batch them).
    """

    def __init__(self, inner):
        import torch  # noqa: F401, PLC0415 - fail here, not in a worker

        self.inner = inner

    def __len__(self) -> int:
        return len(self.inner)

    def __getitem__(self, i):
        import torch  # noqa: PLC0415

        return {k: torch.as_tensor(np.asarray(v)) for k, v in self.inner[int(i)].items()
                if np.asarray(v).dtype.kind not in "USO"}


def torch_dataset(dataset) -> TorchDataset:
    """Wrap an :class:`EpisodeDataset` or :class:`GraspDataset` for PyTorch (needs the ``torch`` extra).

    Args:
      dataset: the dataset to wrap.

    Returns:
      A :class:`TorchDataset`; batch it with ``torch.utils.data.DataLoader`` (shapes as above).
    """
    try:
        return TorchDataset(dataset)
    except ImportError as exc:
        raise DataError("torch_dataset needs PyTorch: pip install 'dexfactory[torch]' (the CPU build is enough)") from exc
