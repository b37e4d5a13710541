"""What every exporter shares: reading an episode directory as one consistent set, and writing
the output directory all at once (a staging directory renamed when complete)."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from dexfactory.data.episodes import LoadedEpisode, NormBounds, list_episodes, read_episode, read_sidecar
from dexfactory.data.splits import MANIFEST_NAME, SPLIT_NAMES, read_split_manifest
from dexfactory.errors import DataError
from dexfactory.staging import staged_output  # noqa: F401 (the exporters import it from here)


@dataclass(frozen=True)
class EpisodeSet:
    """The episodes of one directory, checked to share one hand, joint order and stream layout.

    Attributes:
        directory: the episodes directory.
        paths: its complete episode files, sorted.
        bounds: the normalisation sidecar (joint names, order, bounds).
        cameras: camera name -> frame shape (H, W, 3), the same in every episode.
        tactile: finger name -> map shape (h, w), the same in every episode.
        depth: camera name -> depth map shape (H, W) (uint16 mm), the same in every episode.
        fps: control rate on the common timeline (Hz), from the timestamps.
        lengths: steps per episode.
        splits: split name of each episode (``train``/``val``/``test``) from the directory's
            ``splits.json`` (``dexfactory split``), or None without one. With splits, ``paths``
            are ordered split by split (train, val, test), so each split is one index range.
    """

    directory: Path
    paths: tuple[Path, ...]
    bounds: NormBounds
    cameras: dict[str, tuple[int, int, int]]
    tactile: dict[str, tuple[int, int]]
    depth: dict[str, tuple[int, int]]
    fps: int
    lengths: tuple[int, ...]
    splits: tuple[str, ...] | None = None

    def split_ranges(self) -> dict[str, tuple[int, int]]:
        """``{split: (first, end)}`` episode index ranges (all of them ``train`` without splits)."""
        if self.splits is None:
            return {"train": (0, len(self.paths))}
        out: dict[str, tuple[int, int]] = {}
        for i, s in enumerate(self.splits):
            out[s] = (out.get(s, (i, i))[0], i + 1)
        return out

    @property
    def dof(self) -> int:
        return len(self.bounds.joint_names)

    def read(self, i: int, *, images: bool = True) -> LoadedEpisode:
        return read_episode(self.paths[i], images=images)

    def __iter__(self) -> Iterator[LoadedEpisode]:
        for i in range(len(self.paths)):
            yield self.read(i)


def open_episode_set(directory: str | Path) -> EpisodeSet:
    """Scan an episode directory (shapes only, no frames read) and check it is exportable as one set.

    Args:
        directory: a directory of episode HDF5 files with their ``normalization.json``.

    Returns:
        The :class:`EpisodeSet`.

    Raises:
        DataError: no episodes, a file that fails the schema check, or episodes that disagree
            on joint count, cameras, tactile maps or control rate (naming the file and dataset).
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise DataError(f"{directory}: not an episodes directory")
    paths = tuple(list_episodes(directory))
    if not paths:
        raise DataError(f"{directory}: holds no complete episode files (*.h5); record or generate episodes first")
    bounds = read_sidecar(directory)
    cameras: dict[str, tuple[int, ...]] | None = None
    tactile: dict[str, tuple[int, ...]] | None = None
    depth: dict[str, tuple[int, ...]] | None = None
    fps: int | None = None
    lengths = []
    for path in paths:
        read_episode(path, images=False)  # the schema check, one error naming every problem of the file
        with h5py.File(path, "r") as f:
            dof = f["observations/joint_positions"].shape[-1]
            if dof != len(bounds.joint_names):
                raise DataError(f"{path}: /observations/joint_positions has {dof} joints, the sidecar "
                                f"{directory / 'normalization.json'} names {len(bounds.joint_names)}; "
                                "export episodes of one hand and joint order together")
            cams = {k: tuple(v.shape[1:]) for k, v in f["observations/images"].items()}
            tac = {k: tuple(v.shape[1:]) for k, v in f["observations/tactile"].items()}
            dep = {k: tuple(v.shape[1:]) for k, v in f["observations/depth"].items()} if "observations/depth" in f else {}
            t = f["timestamps"][()]
        if cameras is None:
            cameras, tactile, depth = cams, tac, dep
        elif cams != cameras:
            raise DataError(f"{path}: /observations/images holds {cams}, {paths[0].name} holds {cameras}; "
                            "an exported set needs the same cameras and frame sizes in every episode")
        elif tac != tactile:
            raise DataError(f"{path}: /observations/tactile holds {tac}, {paths[0].name} holds {tactile}; "
                            "an exported set needs the same tactile maps in every episode")
        elif dep != depth:
            raise DataError(f"{path}: /observations/depth holds {dep}, {paths[0].name} holds {depth}; "
                            "an exported set needs depth from the same cameras in every episode")
        if len(t) > 1:
            rate = 1.0 / float(np.median(np.diff(t)))
            if abs(rate - round(rate)) > 1e-3 or (fps is not None and round(rate) != fps):
                raise DataError(f"{path}: /timestamps step at {rate:.4f} Hz, expected "
                                f"{fps if fps is not None else 'a whole number of'} Hz; exported formats need one frame rate")
            fps = round(rate)
        lengths.append(len(t))
    splits = None
    if (directory / MANIFEST_NAME).exists():
        assignment = read_split_manifest(directory).assignment()
        unlisted = [p.name for p in paths if p.name not in assignment]
        if unlisted:
            raise DataError(f"{directory / MANIFEST_NAME}: does not list {unlisted[:3]}{' ...' if len(unlisted) > 3 else ''}; "
                            "write the split again with `dexfactory split` after adding episodes")
        rank = {name: k for k, name in enumerate(SPLIT_NAMES)}
        order = sorted(range(len(paths)), key=lambda i: (rank.get(assignment[paths[i].name], len(rank)), i))
        paths, lengths = tuple(paths[i] for i in order), [lengths[i] for i in order]
        splits = tuple(assignment[p.name] for p in paths)
    return EpisodeSet(directory, paths, bounds, cameras or {}, tactile or {}, depth or {}, fps or 20, tuple(lengths),
                      splits)


def task_text(metadata: dict) -> str:
    """A language instruction for an episode, from its grasp type and object."""
    name = metadata.get("grasp_name")
    if not name:
        from dexfactory.taxonomy import grasp_type  # noqa: PLC0415  (leaf module, no stage import)

        try:
            name = grasp_type(metadata["grasp_type"]).name
        except Exception:  # an unknown id still exports, named by its number
            name = f"grasp type {metadata.get('grasp_type')}"
    return f"{name} grasp of the {str(metadata.get('object_id', 'object')).replace('_', ' ')}, lift and hold"


ProgressFn = Callable[[int], None]
