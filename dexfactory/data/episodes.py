"""Episode HDF5: one file per trajectory (real or sim), the layout of DESIGN.md "Episode HDF5".

Layout (T = control steps on the common timeline, 20 Hz for real collection)::

    /observations/images/{camera}        uint8   (T, H, W, 3)
    /observations/depth/{camera}         uint16  (T, H, W)     mm (optional; sim cameras), 0 = no reading
    /observations/joint_positions        float32 (T, dof)   normalised to [-1, 1] by the sidecar bounds
    /observations/joint_torques          float32 (T, dof)   N·m
    /observations/tactile/{finger}       uint8   (T, h, w)
    /actions                             float32 (T, dof)   target joint positions, normalised like the observations
    /metadata                            JSON string: grasp_type, object_id, success, operator_id, source, practice, ...
    /timestamps                          float64 (T,)       s since episode start
    # optional groups (real episodes add the first two):
    /human/keypoints                     float32 (T, 25, 3) raw human hand pose on the timeline
    /retarget/residual_mm                float32 (T,)
    /extras/...                          anything else (raw streams, phases, contacts)

Every array is chunked along time (images one frame per chunk, so a loader reads single frames)
and gzip-compressed. ``/observations/joint_positions`` and ``/actions`` carry the attribute
``joint_names`` (the joint order of their columns); it must match the sidecar's.

The file is written under ``<name>.h5.partial`` with attribute ``complete = False`` and renamed to
``<name>.h5`` only once everything is written, so a crash never leaves a file that looks finished.
The joint bounds used for normalisation are stored in ``normalization.json`` beside the episodes.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from dexfactory.errors import DataError

SCHEMA_VERSION = 1
SIDECAR_NAME = "normalization.json"
PARTIAL_SUFFIX = ".partial"
REQUIRED_METADATA = ("grasp_type", "object_id", "object_category", "success", "operator_id", "source", "practice")
#: Grid of stored normalised values: every multiple of 2^-24 in [-1, 1] is exact in float32.
NORM_STEP = 2.0**-24


@dataclass(frozen=True)
class NormBounds:
    """Joint-position bounds mapping [lower, upper] to [-1, 1] (from the hand's joint limits)."""

    hand: str
    joint_names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self):
        lo, hi = np.asarray(self.lower, np.float64), np.asarray(self.upper, np.float64)
        if lo.shape != hi.shape or lo.shape != (len(self.joint_names),):
            raise DataError(f"normalisation bounds: lower {lo.shape}, upper {hi.shape} and "
                            f"{len(self.joint_names)} joint names must agree")
        if np.any(hi <= lo):
            raise DataError("normalisation bounds: every upper bound must exceed its lower bound")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)

    @classmethod
    def from_hand(cls, hand) -> "NormBounds":
        return cls(hand.name, tuple(hand.joint_names), np.asarray(hand.norm_lower), np.asarray(hand.norm_upper))

    def normalize(self, q: np.ndarray) -> np.ndarray:
        """Joint values ``(..., dof)`` in radians -> float32 in [-1, 1], on the grid of NORM_STEP.

        Values outside the bounds are clipped to them. Rounding to multiples of 2^-24 (each
        exactly representable in float32 on [-1, 1]) is what makes the round trip exact:
        ``normalize(denormalize(x)) == x`` bit for bit for every stored ``x``, and
        ``|denormalize(normalize(q)) - q| <= (upper - lower) * NORM_STEP / 4`` inside the bounds.

        Args:
          q: joint positions, last axis in ``joint_names`` order.

        Returns:
          float32 array of the same shape.
        """
        q = self._last_dim(q, "q")
        x = 2.0 * (q - self.lower) / (self.upper - self.lower) - 1.0
        return (np.round(np.clip(x, -1.0, 1.0) / NORM_STEP) * NORM_STEP).astype(np.float32)

    def denormalize(self, x: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`normalize`: values in [-1, 1] -> radians (float64).

        Args:
          x: normalised values, last axis in ``joint_names`` order.

        Returns:
          float64 array of the same shape.
        """
        x = self._last_dim(x, "x")
        return (x + 1.0) * 0.5 * (self.upper - self.lower) + self.lower

    def _last_dim(self, a, what: str) -> np.ndarray:
        a = np.asarray(a, np.float64)
        if a.shape[-1:] != (len(self.joint_names),):
            raise DataError(f"normalisation ({self.hand}): {what} has shape {a.shape}, expected (..., "
                            f"{len(self.joint_names)}) in the order {', '.join(self.joint_names)}")
        return a

    def to_json(self) -> dict:
        return {"hand": self.hand, "joint_names": list(self.joint_names),
                "lower": self.lower.tolist(), "upper": self.upper.tolist(), "range": [-1.0, 1.0]}


def write_sidecar(directory: str | Path, bounds: NormBounds) -> Path:
    """Write ``normalization.json`` atomically; refuse to overwrite different bounds."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / SIDECAR_NAME
    if path.exists():
        old = read_sidecar(directory)
        if old.joint_names != bounds.joint_names or not (
                np.allclose(old.lower, bounds.lower) and np.allclose(old.upper, bounds.upper)):
            raise DataError(f"{path}: holds different normalisation bounds (hand {old.hand}); "
                            f"write episodes of hand {bounds.hand} to another directory")
        return path
    tmp = path.with_name(path.name + PARTIAL_SUFFIX)
    tmp.write_text(json.dumps(bounds.to_json(), indent=2))
    os.replace(tmp, path)
    return path


def read_sidecar(directory: str | Path) -> NormBounds:
    path = Path(directory) / SIDECAR_NAME
    try:
        data = json.loads(path.read_text())
        return NormBounds(data["hand"], tuple(data["joint_names"]), np.asarray(data["lower"]),
                          np.asarray(data["upper"]))
    except FileNotFoundError as exc:
        raise DataError(f"{path}: normalisation sidecar missing; episodes need it to be denormalised") from exc
    except (KeyError, ValueError, TypeError) as exc:
        raise DataError(f"{path}: malformed normalisation sidecar ({exc}); regenerate it") from exc


@dataclass
class EpisodeData:
    """One episode on the common timeline, joint values in radians (normalised on write)."""

    timestamps: np.ndarray                      # (T,)
    joint_positions: np.ndarray                 # (T, dof) rad
    joint_torques: np.ndarray                   # (T, dof)
    actions: np.ndarray                         # (T, dof) rad targets
    metadata: dict
    images: dict[str, np.ndarray] = field(default_factory=dict)   # camera -> (T, H, W, 3) uint8
    depth: dict[str, np.ndarray] = field(default_factory=dict)    # camera -> (T, H, W) uint16 mm
    tactile: dict[str, np.ndarray] = field(default_factory=dict)  # finger -> (T, h, w) uint8
    human_keypoints: np.ndarray | None = None   # (T, 25, 3)
    residual_mm: np.ndarray | None = None       # (T,)
    extras: dict[str, np.ndarray] = field(default_factory=dict)   # "a/b" -> array under /extras/a/b


class EpisodeWriter:
    """Crash-safe episode file: raw streams are appended while recording, the aligned episode at the end.

    Use as a context manager. Leaving the block with an exception (a driver timeout, Ctrl-C)
    closes the file with ``complete = False`` and the reason, keeps it only under the
    ``.partial`` name (never picked up by :func:`list_episodes`) and re-raises.
    """

    def __init__(self, path: str | Path, bounds: NormBounds, metadata: dict):
        self.path = Path(path)
        if self.path.suffix != ".h5":
            raise DataError(f"{self.path}: episode files must end in .h5")
        self.tmp_path = self.path.with_name(self.path.name + PARTIAL_SUFFIX)
        self.bounds = bounds
        self.metadata = dict(metadata)
        self._file: h5py.File | None = None
        self._wrote_episode = False

    def __enter__(self) -> "EpisodeWriter":
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if self.path.exists():
            raise DataError(f"{self.path}: already exists; episodes are never overwritten")
        self._file = h5py.File(self.tmp_path, "w")
        self._file.attrs["complete"] = False
        self._file.attrs["schema_version"] = SCHEMA_VERSION
        self._file.attrs["hand"] = self.bounds.hand
        self._file.flush()
        return self

    def append_raw(self, stream: str, timestamps: np.ndarray, values: np.ndarray) -> None:
        """Append samples of one raw sensor stream to ``/raw/<stream>/{t,values}`` (resizable)."""
        f = self._require_open()
        timestamps = np.atleast_1d(np.asarray(timestamps, np.float64))
        values = np.asarray(values)
        if values.shape[0] != timestamps.shape[0]:
            raise DataError(f"raw stream {stream!r}: {values.shape[0]} values for {timestamps.shape[0]} timestamps")
        grp = f.require_group(f"raw/{stream}")
        for name, arr in (("t", timestamps), ("values", values)):
            if name not in grp:
                grp.create_dataset(name, data=arr, maxshape=(None,) + arr.shape[1:],
                                   chunks=(max(1, min(256, len(arr) or 1)),) + arr.shape[1:])
            else:
                ds = grp[name]
                n = ds.shape[0]
                ds.resize(n + arr.shape[0], axis=0)
                ds[n:] = arr

    def write_episode(self, data: EpisodeData) -> None:
        """Write the aligned episode (observations, actions, metadata)."""
        f = self._require_open()
        _write_episode_groups(f, data, self.bounds, {**self.metadata, **data.metadata})
        self._wrote_episode = True

    def flush(self) -> None:
        self._require_open().flush()

    def _require_open(self) -> h5py.File:
        if self._file is None:
            raise DataError(f"{self.path}: writer used outside its `with` block")
        return self._file

    def __exit__(self, exc_type, exc, tb) -> bool:
        f = self._file
        self._file = None
        if exc_type is None and not self._wrote_episode:
            exc_type, exc = DataError, DataError("episode closed before write_episode was called")
        if exc_type is None:
            f.attrs["complete"] = True
            f.close()
            os.replace(self.tmp_path, self.path)
            return False
        f.attrs["complete"] = False
        f.attrs["abort_reason"] = f"{exc_type.__name__}: {exc}"
        f.close()
        return False


def _store(group: h5py.Group, name: str, data: np.ndarray, *, frames: bool = False) -> h5py.Dataset:
    """A chunked, gzip-compressed dataset; ``frames`` = one time step per chunk (images)."""
    data = np.asarray(data)
    if data.ndim == 0 or data.size == 0:
        return group.create_dataset(name, data=data)
    t_chunk = 1 if frames else max(1, min(len(data), 256))
    return group.create_dataset(name, data=data, chunks=(t_chunk,) + data.shape[1:], compression="gzip",
                                compression_opts=1, shuffle=not frames)


def _write_episode_groups(f: h5py.File, data: EpisodeData, bounds: NormBounds, metadata: dict) -> None:
    t = np.asarray(data.timestamps, np.float64)
    T = t.shape[0]
    dof = len(bounds.joint_names)
    for name, arr in (("joint_positions", data.joint_positions), ("joint_torques", data.joint_torques),
                      ("actions", data.actions)):
        if np.shape(arr) != (T, dof):
            raise DataError(f"episode {name}: shape {np.shape(arr)}, expected ({T}, {dof})")
    missing = [k for k in REQUIRED_METADATA if k not in metadata]
    if missing:
        raise DataError(f"episode metadata lacks {missing}; pass them to the writer")
    _store(f, "timestamps", t)
    obs = f.create_group("observations")
    jp = _store(obs, "joint_positions", bounds.normalize(data.joint_positions))
    _store(obs, "joint_torques", np.asarray(data.joint_torques, np.float32))
    act = _store(f, "actions", bounds.normalize(data.actions))
    for ds in (jp, act):
        ds.attrs["normalized"] = True
        ds.attrs["joint_names"] = list(bounds.joint_names)
    img = obs.create_group("images")
    for cam, frames in data.images.items():
        _store(img, cam, np.asarray(frames, np.uint8), frames=True)
    if data.depth:
        dep = obs.create_group("depth")
        for cam, frames in data.depth.items():
            _store(dep, cam, np.asarray(frames, np.uint16), frames=True)
    tac = obs.create_group("tactile")
    for finger, frames in data.tactile.items():
        _store(tac, finger, np.asarray(frames, np.uint8), frames=True)
    if data.human_keypoints is not None:
        _store(f, "human/keypoints", np.asarray(data.human_keypoints, np.float32))
    if data.residual_mm is not None:
        _store(f, "retarget/residual_mm", np.asarray(data.residual_mm, np.float32))
    for key, arr in data.extras.items():
        _store(f, f"extras/{key}", np.asarray(arr))
    meta = dict(metadata)
    meta.setdefault("hand", bounds.hand)
    meta["n_steps"] = int(T)
    f.create_dataset("metadata", data=json.dumps(meta, default=_json_default))


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def write_episode(path: str | Path, data: EpisodeData, bounds: NormBounds) -> Path:
    """Write a whole episode in one go (sim episodes); same crash-safety as :class:`EpisodeWriter`."""
    with EpisodeWriter(path, bounds, {}) as w:
        w.write_episode(data)
    write_sidecar(Path(path).parent, bounds)
    return Path(path)


REQUIRED_DATASETS = ("timestamps", "observations/joint_positions", "observations/joint_torques", "actions", "metadata")
REQUIRED_GROUPS = ("observations/images", "observations/tactile")


def check_episode(path: str | Path, bounds: NormBounds | None = None) -> list[str]:
    """Every schema deviation of an episode file, each as ``"/path/inside: problem"`` (empty = valid).

    Shared by sim and real episodes. ``bounds`` (the directory's sidecar) adds the joint-order
    and dof checks against it.

    Args:
      path: an episode ``.h5`` (or a ``.partial`` left by an interrupted writer).
      bounds: the normalisation sidecar the file must agree with.

    Returns:
      The problems found, in file order; ``"/: ..."`` for the file as a whole.
    """
    path = Path(path)
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        return [f"/: cannot open as HDF5 ({exc}); the file is truncated or not HDF5: delete it and record "
                "(or roll out) the episode again"]
    problems: list[str] = []
    try:
        with f:
            _check_open(f, bounds, problems)
    except (OSError, KeyError, RuntimeError) as exc:  # a truncated file can open yet fail on reading a dataset
        problems.append(f"/: unreadable ({exc}); the file is truncated: delete it and record the episode again")
    return problems


def _check_open(f: h5py.File, bounds: NormBounds | None, problems: list[str]) -> None:
    if not bool(f.attrs.get("complete", False)):
        problems.append("/: attribute 'complete' is not True (interrupted episode)")
    for key in REQUIRED_DATASETS:
        if key not in f:
            problems.append(f"/{key}: missing")
        elif not isinstance(f[key], h5py.Dataset):
            problems.append(f"/{key}: is a group, expected a dataset")
    for key in REQUIRED_GROUPS:
        if key not in f:
            problems.append(f"/{key}: missing group")
        elif not isinstance(f[key], h5py.Group):
            problems.append(f"/{key}: is a dataset, expected a group")
    meta = {}
    if isinstance(f.get("metadata"), h5py.Dataset):
        try:
            meta = json.loads(f["metadata"][()])
        except (ValueError, TypeError) as exc:
            problems.append(f"/metadata: not JSON ({exc})")
        else:
            missing = [k for k in REQUIRED_METADATA if k not in meta]
            if missing:
                problems.append(f"/metadata: lacks {missing}")
            if meta.get("source") not in ("sim", "real", None):
                problems.append(f"/metadata: source {meta.get('source')!r}, expected 'sim' or 'real'")
    T = None
    if isinstance(f.get("timestamps"), h5py.Dataset):
        ts = f["timestamps"]
        if ts.ndim != 1 or ts.dtype != np.float64:
            problems.append(f"/timestamps: {ts.dtype} {ts.shape}, expected float64 (T,)")
        else:
            T = ts.shape[0]
            if T == 0:
                problems.append("/timestamps: episode has no steps")
            elif np.any(np.diff(ts[()]) <= 0):
                problems.append("/timestamps: not strictly increasing")
    dof = None
    jp = f.get("observations/joint_positions")
    if isinstance(jp, h5py.Dataset) and jp.ndim == 2:
        dof = jp.shape[1]
    if bounds is not None and dof is not None and dof != len(bounds.joint_names):
        problems.append(f"/observations/joint_positions: dof {dof} does not match the sidecar's "
                        f"{len(bounds.joint_names)} joints (hand {bounds.hand})")
    for key in ("observations/joint_positions", "observations/joint_torques", "actions"):
        ds = f.get(key)
        if not isinstance(ds, h5py.Dataset):
            continue
        want = (T if T is not None else ds.shape[0], dof if dof is not None else ds.shape[-1])
        if ds.dtype != np.float32 or ds.shape != want:
            problems.append(f"/{key}: {ds.dtype} {ds.shape}, expected float32 ({want[0]}, {want[1]})")
            continue
        v = ds[()]
        if not np.all(np.isfinite(v)):
            problems.append(f"/{key}: non-finite values")
        elif key != "observations/joint_torques" and v.size and (v.min() < -1.0 - 1e-4 or v.max() > 1.0 + 1e-4):
            problems.append(f"/{key}: outside [-1, 1] (not normalised by the sidecar bounds)")
        if key != "observations/joint_torques":
            names = ds.attrs.get("joint_names")
            if names is not None and bounds is not None and tuple(str(n) for n in names) != bounds.joint_names:
                problems.append(f"/{key}: joint order {list(map(str, names))} differs from the sidecar's "
                                f"{list(bounds.joint_names)}; episodes of one directory must share one joint order")
    T_ = T if T is not None else -1
    if isinstance(f.get("observations/images"), h5py.Group):
        for cam, ds in f["observations/images"].items():
            if not isinstance(ds, h5py.Dataset) or ds.dtype != np.uint8 or ds.ndim != 4 or ds.shape[0] != T_ \
                    or ds.shape[-1] != 3:
                got = f"{ds.dtype} {ds.shape}" if isinstance(ds, h5py.Dataset) else "a group"
                problems.append(f"/observations/images/{cam}: {got}, expected uint8 ({T}, H, W, 3)")
    if "observations/depth" in f:
        images = f["observations/images"] if isinstance(f.get("observations/images"), h5py.Group) else {}
        for cam, ds in f["observations/depth"].items():
            shape = images[cam].shape[1:3] if cam in images else None
            if not isinstance(ds, h5py.Dataset) or ds.dtype != np.uint16 or ds.ndim != 3 or ds.shape[0] != T_:
                got = f"{ds.dtype} {ds.shape}" if isinstance(ds, h5py.Dataset) else "a group"
                problems.append(f"/observations/depth/{cam}: {got}, expected uint16 ({T}, H, W) mm")
            elif shape is not None and ds.shape[1:] != shape:
                problems.append(f"/observations/depth/{cam}: {ds.shape[1:]} pixels, its image has {shape}")
    if isinstance(f.get("observations/tactile"), h5py.Group):
        for finger, ds in f["observations/tactile"].items():
            if not isinstance(ds, h5py.Dataset) or ds.dtype != np.uint8 or ds.ndim != 3 or ds.shape[0] != T_:
                got = f"{ds.dtype} {ds.shape}" if isinstance(ds, h5py.Dataset) else "a group"
                problems.append(f"/observations/tactile/{finger}: {got}, expected uint8 ({T}, h, w)")
    if meta.get("source") == "real":
        if "human/keypoints" not in f or f["human/keypoints"].shape[:1] != (T,):
            problems.append("/human/keypoints: real episode lacks it, expected (T, 25, 3)")
        if "retarget/residual_mm" not in f or f["retarget/residual_mm"].shape != (T,):
            problems.append("/retarget/residual_mm: real episode lacks it, expected (T,)")


def validate_episode(path: str | Path, bounds: NormBounds | None = None) -> None:
    """Raise :class:`DataError` naming ``path`` and every schema problem (with its path inside the file)."""
    problems = check_episode(path, bounds)
    if problems:
        raise DataError(f"{path}: not a valid episode: " + "; ".join(problems))


def check_episode_dirs(directories, *, partial: bool = True) -> dict[Path, list[str]]:
    """Check every episode of one or more directories (sim, real, mixed) as one dataset.

    Each file is checked against its directory's sidecar; the sidecars of all directories must
    agree on the joint order (a sim set and a real set loaded together must share it).

    Args:
      directories: episode directories.
      partial: also report ``.partial`` files left by interrupted writers.

    Returns:
      ``{path: problems}`` for every file or sidecar with a problem (empty = all valid).
    """
    report: dict[Path, list[str]] = {}
    first: tuple[Path, NormBounds] | None = None
    for directory in map(Path, directories):
        if not directory.is_dir():
            report[directory] = ["not a directory of episodes"]
            continue
        try:
            bounds = read_sidecar(directory)
        except DataError as exc:
            report[directory / SIDECAR_NAME] = [str(exc).split(": ", 1)[-1]]
            bounds = None
        if bounds is not None:
            if first is None:
                first = (directory / SIDECAR_NAME, bounds)
            elif bounds.joint_names != first[1].joint_names:
                report[directory / SIDECAR_NAME] = [
                    f"joint_names: order {list(bounds.joint_names)} (hand {bounds.hand}) differs from "
                    f"{first[0]}'s {list(first[1].joint_names)} (hand {first[1].hand}); re-export one set "
                    "in the other's joint order before using them together"]
        files = list_episodes(directory) + (list_incomplete(directory) if partial else [])
        if not files and bounds is not None:
            report.setdefault(directory, []).append("no episode files (*.h5)")
        for path in files:
            problems = check_episode(path, bounds)
            if problems:
                report[path] = problems
    return report


@dataclass
class LoadedEpisode:
    path: Path
    metadata: dict
    timestamps: np.ndarray
    joint_positions: np.ndarray        # normalised, as stored
    joint_torques: np.ndarray
    actions: np.ndarray                # normalised, as stored
    images: dict[str, np.ndarray]
    tactile: dict[str, np.ndarray]
    depth: dict[str, np.ndarray]
    human_keypoints: np.ndarray | None
    residual_mm: np.ndarray | None
    extras: dict[str, np.ndarray]


def read_episode(path: str | Path, *, images: bool = True) -> LoadedEpisode:
    """Read an episode back (``images=False`` skips camera frames for fast QA passes)."""
    path = Path(path)
    validate_episode(path)
    with h5py.File(path, "r") as f:
        extras: dict[str, np.ndarray] = {}
        if "extras" in f:
            f["extras"].visititems(lambda k, v: extras.__setitem__(k, v[()]) if isinstance(v, h5py.Dataset) else None)
        return LoadedEpisode(
            path=path,
            metadata=json.loads(f["metadata"][()]),
            timestamps=f["timestamps"][()],
            joint_positions=f["observations/joint_positions"][()],
            joint_torques=f["observations/joint_torques"][()],
            actions=f["actions"][()],
            images={k: v[()] for k, v in f["observations/images"].items()} if images else {},
            tactile={k: v[()] for k, v in f["observations/tactile"].items()},
            depth={k: v[()] for k, v in f["observations/depth"].items()} if images and "observations/depth" in f else {},
            human_keypoints=f["human/keypoints"][()] if "human/keypoints" in f else None,
            residual_mm=f["retarget/residual_mm"][()] if "retarget/residual_mm" in f else None,
            extras=extras,
        )


def read_metadata(path: str | Path) -> dict:
    """The ``/metadata`` JSON of an episode file alone (splits, datasheets: no arrays read).

    Args:
      path: an episode ``.h5``.

    Returns:
      The metadata dict.
    """
    path = Path(path)
    try:
        with h5py.File(path, "r") as f:
            return json.loads(f["metadata"][()])
    except OSError as exc:
        raise DataError(f"{path}: cannot open as HDF5 ({exc}); the file is truncated or not an episode") from exc
    except KeyError as exc:
        raise DataError(f"{path}: /metadata missing; not an episode file") from exc
    except (ValueError, TypeError) as exc:
        raise DataError(f"{path}: /metadata is not JSON ({exc})") from exc


def list_episodes(directory: str | Path) -> list[Path]:
    """Complete episode files of a directory, sorted (``.partial`` files are never listed)."""
    return sorted(p for p in Path(directory).glob("*.h5") if p.is_file())


def list_incomplete(directory: str | Path) -> list[Path]:
    """Interrupted episodes left under their ``.partial`` name."""
    return sorted(Path(directory).glob("*.h5" + PARTIAL_SUFFIX))
