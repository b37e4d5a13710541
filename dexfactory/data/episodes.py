"""Episode HDF5: one file per trajectory (real or sim), the layout of DESIGN.md "Episode HDF5".

Layout (T = control steps on the common timeline, 20 Hz for real collection)::

    /observations/images/{camera}        uint8   (T, H, W, 3)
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
    f.create_dataset("timestamps", data=t)
    obs = f.create_group("observations")
    jp = obs.create_dataset("joint_positions", data=bounds.normalize(data.joint_positions))
    jp.attrs["normalized"] = True
    obs.create_dataset("joint_torques", data=np.asarray(data.joint_torques, np.float32))
    act = f.create_dataset("actions", data=bounds.normalize(data.actions))
    act.attrs["normalized"] = True
    img = obs.create_group("images")
    for cam, frames in data.images.items():
        img.create_dataset(cam, data=np.asarray(frames, np.uint8), compression="gzip", compression_opts=1)
    tac = obs.create_group("tactile")
    for finger, frames in data.tactile.items():
        tac.create_dataset(finger, data=np.asarray(frames, np.uint8), compression="gzip", compression_opts=1)
    if data.human_keypoints is not None:
        f.create_dataset("human/keypoints", data=np.asarray(data.human_keypoints, np.float32))
    if data.residual_mm is not None:
        f.create_dataset("retarget/residual_mm", data=np.asarray(data.residual_mm, np.float32))
    for key, arr in data.extras.items():
        f.create_dataset(f"extras/{key}", data=np.asarray(arr))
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


def check_episode(path: str | Path, bounds: NormBounds | None = None) -> list[str]:
    """Return the schema problems of an episode file (empty list = valid)."""
    path = Path(path)
    problems: list[str] = []
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        return [f"cannot open as HDF5 ({exc})"]
    with f:
        if not bool(f.attrs.get("complete", False)):
            problems.append("attribute 'complete' is not True (interrupted episode)")
        for key in ("timestamps", "observations/joint_positions", "observations/joint_torques", "actions",
                    "metadata", "observations/images", "observations/tactile"):
            if key not in f:
                problems.append(f"missing /{key}")
        if problems:
            return problems
        T = f["timestamps"].shape[0]
        if T == 0:
            problems.append("episode has no steps")
        if np.any(np.diff(f["timestamps"][()]) <= 0):
            problems.append("/timestamps not strictly increasing")
        dof = f["observations/joint_positions"].shape[-1]
        if bounds is not None and dof != len(bounds.joint_names):
            problems.append(f"dof {dof} does not match the sidecar's {len(bounds.joint_names)} joints")
        for key in ("observations/joint_positions", "observations/joint_torques", "actions"):
            ds = f[key]
            if ds.dtype != np.float32 or ds.shape != (T, dof):
                problems.append(f"/{key}: {ds.dtype} {ds.shape}, expected float32 ({T}, {dof})")
            elif not np.all(np.isfinite(ds[()])):
                problems.append(f"/{key}: non-finite values")
        for key in ("observations/joint_positions", "actions"):
            v = f[key][()]
            if v.size and (v.min() < -1.0 - 1e-4 or v.max() > 1.0 + 1e-4):
                problems.append(f"/{key}: outside [-1, 1] (not normalised by the sidecar bounds)")
        for cam, ds in f["observations/images"].items():
            if ds.dtype != np.uint8 or ds.ndim != 4 or ds.shape[0] != T or ds.shape[-1] != 3:
                problems.append(f"/observations/images/{cam}: {ds.dtype} {ds.shape}, expected uint8 ({T}, H, W, 3)")
        for finger, ds in f["observations/tactile"].items():
            if ds.dtype != np.uint8 or ds.ndim != 3 or ds.shape[0] != T:
                problems.append(f"/observations/tactile/{finger}: {ds.dtype} {ds.shape}, expected uint8 ({T}, h, w)")
        try:
            meta = json.loads(f["metadata"][()])
        except (ValueError, TypeError) as exc:
            problems.append(f"/metadata is not JSON ({exc})")
            meta = {}
        missing = [k for k in REQUIRED_METADATA if k not in meta]
        if missing:
            problems.append(f"/metadata lacks {missing}")
        if meta.get("source") == "real":
            if "human/keypoints" not in f or f["human/keypoints"].shape[:1] != (T,):
                problems.append("real episode lacks /human/keypoints (T, 25, 3)")
            if "retarget/residual_mm" not in f or f["retarget/residual_mm"].shape != (T,):
                problems.append("real episode lacks /retarget/residual_mm (T,)")
    return problems


def validate_episode(path: str | Path, bounds: NormBounds | None = None) -> None:
    """Raise :class:`DataError` listing every schema problem of ``path``."""
    problems = check_episode(path, bounds)
    if problems:
        raise DataError(f"{path}: not a valid episode: " + "; ".join(problems))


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
