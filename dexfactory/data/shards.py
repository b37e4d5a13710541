"""Columnar grasp shards + manifest (DESIGN.md "Shards").

A synthesis job writes its grasps as ``grasps-NNNNN.h5`` files, one HDF5 dataset per column
(arrays over the N rows of the shard; the randomised physics of each validation replica under
the group ``params/``). Every shard is written to a temporary name and renamed when complete;
``manifest.json`` is written last (temporary name + rename) and lists the shards, their row
counts and sha256 checksums (``dexfactory.data.integrity``; ``dexfactory check`` verifies them),
the counts per (grasp_type, object_category), the job config and its hash. A reader only
trusts shards the manifest lists, so a killed job never exposes a partial shard, and a restart
with the same config resumes from the manifest (:class:`ShardStore`).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from dexfactory.data.integrity import CHECKSUM, check_mergeable, file_sha256, verify_shard_checksum
from dexfactory.data.record import COLUMNS, PARAMS_GROUP, REQUIRED, STRING, Grasps, check_record
from dexfactory.errors import DataError

MANIFEST = "manifest.json"
FORMAT = "dexfactory-grasps"
FORMAT_VERSION = 1
SHARD_PATTERN = "grasps-{index:05d}.h5"

# The required columns, name -> (numpy dtype, trailing rank); derived from the declared schema
# (dexfactory/data/record.py), kept for readers written against it.
GRASP_COLUMNS: dict[str, tuple[str, int]] = {name: (COLUMNS[name].dtype, COLUMNS[name].rank) for name in REQUIRED}


def config_hash(config: Mapping) -> str:
    """sha256 of the config as canonical JSON (sorted keys), the identity of a job.

    Args:
      config: the job config (JSON-able; other values are written with ``str``).

    Returns:
      The hex digest.
    """
    text = json.dumps(config, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _atomic_write_text(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


def _write_dataset(group: h5py.Group, name: str, values, dtype: str | None) -> None:
    arr = np.asarray(values)
    if dtype == STRING or arr.dtype.kind in "UOS":
        group.create_dataset(name, data=np.asarray(arr, dtype=object).astype(str).tolist() if arr.ndim else str(arr),
                             dtype=h5py.string_dtype())
        return
    if dtype is not None:
        arr = arr.astype(dtype)
    # lzf: fast, built into h5py, worthwhile for the (rows, fingers, H, W) tactile maps.
    kwargs = {"compression": "lzf", "chunks": True} if arr.ndim >= 2 and arr.size > 0 else {}
    group.create_dataset(name, data=arr, **kwargs)


def write_shard(path: str | Path, columns: Mapping[str, np.ndarray], params: Mapping[str, np.ndarray] | None = None,
                attrs: Mapping | None = None) -> int:
    """Write one complete shard atomically (temporary name, fsync, rename). Returns its row count.

    Args:
      path: the shard file to write (``grasps-NNNNN.h5``).
      columns: every required column of the grasp record (``dexfactory.data.record.RECORD``),
        optionally the others; an undeclared column raises.
      params: the randomised physics per replica, each ``(rows, replicas, ...)``.
      attrs: file attributes (JSON-encoded unless int, float or str).

    Returns:
      The row count.

    Raises:
      DataError: the columns do not match the record (see ``record.check_record``).
    """
    path = Path(path)
    params = dict(params or {})
    rows = check_record(columns, params, where=f"{path}: grasp batch")
    tmp = path.with_name(path.name + ".tmp")
    with h5py.File(tmp, "w") as fh:
        fh.attrs["format"] = FORMAT
        fh.attrs["format_version"] = FORMAT_VERSION
        fh.attrs["rows"] = rows
        for key, value in (attrs or {}).items():
            fh.attrs[key] = value if isinstance(value, (int, float, str)) else json.dumps(value, default=str)
        for name, values in columns.items():
            _write_dataset(fh, name, values, COLUMNS[name].dtype)
        group = fh.create_group(PARAMS_GROUP)
        for name, values in params.items():
            _write_dataset(group, name, values, None)
    with open(tmp, "rb+") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)
    return rows


def read_shard(path: str | Path) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Read every column (and ``params/``) of one shard into numpy arrays.

    Args:
      path: a ``grasps-NNNNN.h5`` file.

    Returns:
      ``(columns, params)``: name -> array over rows, for the columns and the ``params/`` group.

    Raises:
      DataError: the file is missing, corrupt or not a grasp shard.
    """
    path = Path(path)
    try:
        with h5py.File(path, "r") as fh:
            if fh.attrs.get("format") != FORMAT:
                raise DataError(f"{path}: not a dexfactory grasp shard (format attribute {fh.attrs.get('format')!r})")
            columns = {}
            for name, ds in fh.items():
                if isinstance(ds, h5py.Dataset):
                    columns[name] = _read_dataset(ds)
            params = {name: _read_dataset(ds) for name, ds in fh[PARAMS_GROUP].items()} if PARAMS_GROUP in fh else {}
    except OSError as exc:
        raise DataError(f"{path}: cannot read the shard ({exc}); it is missing or corrupt — rerun the job to rewrite it") from exc
    return columns, params


def _read_dataset(ds: h5py.Dataset) -> np.ndarray:
    if h5py.check_string_dtype(ds.dtype) is not None:
        return np.asarray(ds.asstr()[...], dtype=str)
    return ds[...]


# ---------------------------------------------------------------------------------------------
# Manifest + resumable store


def _count_pairs(grasp_type: np.ndarray, category: np.ndarray, success: np.ndarray) -> list[dict]:
    out: dict[tuple[int, str], list[int]] = {}
    for t, c, s in zip(np.asarray(grasp_type).tolist(), np.asarray(category).tolist(), np.asarray(success).tolist()):
        entry = out.setdefault((int(t), str(c)), [0, 0])
        entry[0] += 1
        entry[1] += int(bool(s))
    return [{"grasp_type": t, "object_category": c, "rows": n, "success": s} for (t, c), (n, s) in sorted(out.items())]


def _merge_counts(lists: Iterable[list[dict]]) -> list[dict]:
    total: dict[tuple[int, str], list[int]] = {}
    for entries in lists:
        for e in entries:
            acc = total.setdefault((e["grasp_type"], e["object_category"]), [0, 0])
            acc[0] += e["rows"]
            acc[1] += e["success"]
    return [{"grasp_type": t, "object_category": c, "rows": n, "success": s} for (t, c), (n, s) in sorted(total.items())]


@dataclass
class ShardStore:
    """A job's output directory: shards + manifest, resumable and guarded by the config hash.

    Opening a directory that already has a manifest resumes it when the config hash matches and
    raises :class:`DataError` otherwise. Files the manifest does not list (a temporary file, or a
    shard renamed just before the job was killed and before the manifest caught up) are deleted:
    the job regenerates that chunk deterministically, so nothing is lost or duplicated.
    """

    out_dir: Path
    config: dict
    code_version: str = ""
    manifest: dict = field(default_factory=dict)

    @classmethod
    def open(cls, out_dir: str | Path, config: Mapping, *, code_version: str = "") -> "ShardStore":
        """Open (resume) or create the job directory ``out_dir``.

        Args:
          out_dir: the job's output directory (created if missing).
          config: the job config (JSON-able); its hash guards a resume.
          code_version: written into the manifest and every shard.

        Returns:
          The store, its manifest loaded or freshly written.

        Raises:
          DataError: the directory holds a job with a different config.
        """
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        config = json.loads(json.dumps(dict(config), default=str))
        digest = config_hash(config)
        manifest_path = out_dir / MANIFEST
        if manifest_path.exists():
            manifest = load_manifest(out_dir)
            if manifest.get("config_hash") != digest:
                changed = sorted(k for k in set(config) | set(manifest.get("config", {}))
                                 if config.get(k) != manifest.get("config", {}).get(k))
                raise DataError(
                    f"{manifest_path}: this directory holds a job with a different config "
                    f"(fields that differ: {', '.join(changed) or 'unknown'}). Rerun with the original "
                    f"settings to resume, or pass a new --out directory."
                )
        else:
            manifest = {
                "format": FORMAT,
                "format_version": FORMAT_VERSION,
                "code_version": code_version,
                "config": config,
                "config_hash": digest,
                "shards": [],
                "total_rows": 0,
                "total_success": 0,
                "counts": [],
                "state": {},
                "complete": False,
            }
        store = cls(out_dir=out_dir, config=config, code_version=code_version, manifest=manifest)
        store._remove_unlisted()
        if not manifest_path.exists():
            store._write_manifest()
        return store

    @property
    def config_hash(self) -> str:
        return self.manifest["config_hash"]

    def _remove_unlisted(self) -> None:
        listed = {s["file"] for s in self.manifest["shards"]}
        for path in list(self.out_dir.glob("grasps-*.h5")) + list(self.out_dir.glob("grasps-*.h5.tmp")):
            if path.name not in listed:
                path.unlink()
        for path in self.out_dir.glob(MANIFEST + ".tmp"):
            path.unlink()

    def completed_chunks(self) -> set[tuple[int, int]]:
        """Returns: ``{(round, chunk)}`` of every chunk already stored (an empty chunk included)."""
        return {(s["round"], s["chunk"]) for s in self.manifest["shards"]}

    def shard_paths(self) -> list[Path]:
        """Returns: the paths of the stored (non-empty) shards, in manifest order."""
        return [self.out_dir / s["file"] for s in self.manifest["shards"] if s["file"]]

    def append(self, columns: Mapping[str, np.ndarray], params: Mapping[str, np.ndarray] | None = None, *,
               round: int, chunk: int, stats: Mapping | None = None, state: Mapping | None = None) -> Path | None:
        """Write the next shard, then rewrite the manifest to list it (and any job ``state``).

        Args:
          columns: the chunk's rows (see :func:`write_shard`); no rows = no file, the chunk is
            still recorded so a resume skips it.
          params: the randomised physics per replica.
          round: the round index.
          chunk: the chunk index within the round.
          stats: JSON-able chunk statistics (per-type candidate counts, timing), kept in the
            shard's manifest entry so job statistics survive a resume.
          state: job-level state merged into the manifest's ``state``.

        Returns:
          The shard's path, or None for a chunk without rows.

        Raises:
          DataError: the chunk is already stored, or the columns do not match the record.
        """
        if (round, chunk) in self.completed_chunks():
            raise DataError(f"{self.out_dir}: round {round} chunk {chunk} is already stored; refusing to duplicate it")
        rows = len(np.asarray(columns["grasp_type"]))
        path = None
        if rows:
            index = sum(1 for s in self.manifest["shards"] if s["file"])
            path = self.out_dir / SHARD_PATTERN.format(index=index)
            write_shard(path, columns, params, attrs={"round": round, "chunk": chunk,
                                                      "config_hash": self.config_hash,
                                                      "code_version": self.code_version})
            digest = file_sha256(path)  # of the finalised file: `dexfactory check` compares against it
        # A chunk with no surviving candidates is still recorded (file null) so a resume skips it.
        counts = _count_pairs(columns["grasp_type"], columns["object_category"], columns["success"]) if rows else []
        self.manifest["shards"].append({
            "file": path.name if path else None, "rows": rows, "success": int(np.sum(columns["success"])),
            "round": round, "chunk": chunk, "counts": counts,
            "stats": json.loads(json.dumps(dict(stats or {}), default=str)),
            **({CHECKSUM: digest} if path else {}),
        })
        if state:
            self.manifest["state"].update(json.loads(json.dumps(dict(state), default=str)))
        self._refresh_totals()
        self._write_manifest()
        return path

    def update_state(self, complete: bool | None = None, **state) -> None:
        """Record job-level state (round statistics, timing) in the manifest.

        Args:
          complete: mark the job complete (or not); None leaves the flag.
          **state: JSON-able values merged into the manifest's ``state``.
        """
        self.manifest["state"].update(json.loads(json.dumps(state, default=str)))
        if complete is not None:
            self.manifest["complete"] = bool(complete)
        self._write_manifest()

    def _refresh_totals(self) -> None:
        shards = self.manifest["shards"]
        self.manifest["total_rows"] = int(sum(s["rows"] for s in shards))
        self.manifest["total_success"] = int(sum(s["success"] for s in shards))
        self.manifest["counts"] = _merge_counts(s["counts"] for s in shards)

    def _write_manifest(self) -> None:
        _atomic_write_text(self.out_dir / MANIFEST, json.dumps(self.manifest, indent=1, sort_keys=True))


def load_manifest(path: str | Path) -> dict:
    """Read ``manifest.json`` of a job directory (or the manifest file itself).

    Args:
      path: the job directory, or its manifest file.

    Returns:
      The manifest as a dict (shards, counts, config, config_hash, state).

    Raises:
      DataError: no manifest, not JSON, or not a dexfactory grasp manifest.
    """
    path = Path(path)
    manifest_path = path / MANIFEST if path.is_dir() else path
    try:
        manifest = json.loads(manifest_path.read_text())
    except FileNotFoundError as exc:
        raise DataError(f"{manifest_path}: no manifest; point at a directory written by `dexfactory synth`") from exc
    except json.JSONDecodeError as exc:
        raise DataError(f"{manifest_path}: manifest is not valid JSON ({exc}); rerun the job to rewrite it") from exc
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        found = manifest.get("format") if isinstance(manifest, dict) else type(manifest).__name__
        raise DataError(f"{manifest_path}: not a dexfactory grasp manifest (format {found!r})")
    _check_manifest_shape(manifest, manifest_path)
    return manifest


# What every reader takes from a manifest's shard entry: field -> accepted types.
_SHARD_FIELDS = {"file": (str, type(None)), "rows": (int,), "success": (int,), "round": (int,), "chunk": (int,)}


def _check_manifest_shape(manifest: dict, where: Path) -> None:
    """Raise a DataError naming the field if a manifest lacks the structure readers index."""
    fix = "the manifest was edited or damaged; restore it, or rerun the job into a new --out"
    shards = manifest.get("shards")
    if not isinstance(shards, list):
        raise DataError(f"{where}: field 'shards' is {type(shards).__name__}, not a list; {fix}")
    for k, entry in enumerate(shards):
        if not isinstance(entry, dict):
            raise DataError(f"{where}: field 'shards[{k}]' is {type(entry).__name__}, not a shard entry; {fix}")
        for name, types in _SHARD_FIELDS.items():
            value = entry.get(name)
            if name not in entry or not isinstance(value, types) or isinstance(value, bool):
                raise DataError(f"{where}: field 'shards[{k}].{name}' is {value!r}; {fix}")
        for name, types in (("stats", dict), ("counts", list)):
            if name in entry and not isinstance(entry[name], types):
                raise DataError(f"{where}: field 'shards[{k}].{name}' is {entry[name]!r}; {fix}")
        if not isinstance(entry.get(CHECKSUM, ""), str):
            raise DataError(f"{where}: field 'shards[{k}].{CHECKSUM}' is {entry[CHECKSUM]!r}, not a hex digest; {fix}")
        if isinstance(entry["file"], str) and ("/" in entry["file"] or entry["file"] in ("", ".", "..")):
            raise DataError(f"{where}: field 'shards[{k}].file' is {entry['file']!r}, not a shard file name; {fix}")
    for name, types in (("config", (dict,)), ("state", (dict,)), ("counts", (list,)),
                        ("total_rows", (int,)), ("total_success", (int,))):
        if name in manifest and not isinstance(manifest[name], types):
            raise DataError(f"{where}: field '{name}' is {manifest[name]!r}; {fix}")


# ---------------------------------------------------------------------------------------------
# Reading grasps back


@dataclass
class GraspTable:
    """Grasp rows read from shards: ``columns[name]`` is an array over rows, ``params`` per replica.

    Columns are those of the grasp record (``dexfactory.data.record.RECORD``); ``table[name]``
    reads one, ``table.grasps()`` gives the poses as arrays for validation or rendering.
    """

    columns: dict[str, np.ndarray]
    params: dict[str, np.ndarray]
    manifest: dict | None = None

    def __len__(self) -> int:
        return len(self.columns["grasp_type"]) if "grasp_type" in self.columns else 0

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __contains__(self, name: str) -> bool:
        return name in self.columns

    def select(self, mask_or_index) -> "GraspTable":
        """Rows by boolean mask or index array.

        Args:
          mask_or_index: a boolean mask over the rows, or row indices.

        Returns:
          A table of those rows (columns and ``params``), the same manifest.
        """
        return GraspTable({k: v[mask_or_index] for k, v in self.columns.items()},
                          {k: v[mask_or_index] for k, v in self.params.items()}, self.manifest)

    def grasps(self) -> Grasps:
        """The rows' grasp poses as :class:`~dexfactory.data.record.Grasps`, straight from the
        columns (float64; ``root_quat`` renormalised after its float32 storage).

        Returns:
          ``Grasps`` over every row of the table.

        Raises:
          DataError: the table lacks a pose column (it was opened with ``columns=`` leaving one out).
        """
        missing = [c for c in ("root_pos", "root_quat", "pregrasp_q", "grasp_q", "squeeze_q") if c not in self.columns]
        if missing:
            raise DataError(f"grasp table lacks {missing}; open it without a columns= filter that drops them")
        return Grasps.from_columns(self.columns, normalise_quat=True)


def _type_ids(grasp_type) -> set[int]:
    values = grasp_type if isinstance(grasp_type, (list, tuple, set)) else [grasp_type]
    ids = set()
    for v in values:
        if isinstance(v, (int, np.integer)):
            ids.add(int(v))
        else:
            from dexfactory.taxonomy import grasp_type as lookup  # names -> Feix ids

            ids.add(int(lookup(v).id))
    return ids


def open_grasps(path: str | Path | Sequence[str | Path], *, grasp_type=None, category=None,
                success: bool | None = None, columns: Iterable[str] | None = None,
                verify: bool = True) -> GraspTable:
    """Read grasps from a job directory (shards listed in its manifest), several runs of one job
    config, or one shard file.

    Args:
      path: a job directory (its manifest lists the shards), one ``grasps-*.h5`` file, or a list
        of job directories to read as one table (they must share hand and config hash).
      grasp_type: keep this Feix id or name (or list of them).
      category: keep this object category (or list).
      success: keep only successes (True) or failures (False).
      columns: keep only these columns (default: all).
      verify: check each listed shard's sha256 against its manifest entry before reading it: one
        extra sequential read of the file, and a damaged shard is refused with its name instead of
        being handed to HDF5 (which can hang or return garbage on corrupt metadata). Shards of
        manifests without checksums, and a lone shard file, are read unchecked.

    Returns:
      A :class:`GraspTable` of the matching rows (with several directories, the first one's
      manifest).

    Raises:
      DataError: the path is neither, a listed shard is missing, unreadable or (``verify``) fails
        its checksum, or the directories are runs of different hands or configs.
    """
    if isinstance(path, (list, tuple)):
        paths = [Path(p) for p in path]
        if not paths:
            raise DataError("open_grasps: no job directories given")
        if len(paths) > 1:
            manifests = [(str(p), load_manifest(p)) for p in paths]
            hands = {str(p): set(map(str, open_grasps(p, columns=["hand"])["hand"])) for p in paths}
            check_mergeable(manifests, hands)
            parts = [open_grasps(p, grasp_type=grasp_type, category=category, success=success, columns=columns,
                                 verify=verify) for p in paths]
            parts = [t for t in parts if len(t)]
            if not parts:
                return GraspTable({}, {}, manifests[0][1])
            cols = {k: np.concatenate([t.columns[k] for t in parts]) for k in parts[0].columns}
            params = ({k: np.concatenate([t.params[k] for t in parts]) for k in parts[0].params}
                      if all(set(t.params) == set(parts[0].params) for t in parts) else {})
            return GraspTable(cols, params, manifests[0][1])
        path = paths[0]
    path = Path(path)
    checksums: dict[Path, str | None] = {}
    if path.is_dir():
        manifest = load_manifest(path)
        files = [path / s["file"] for s in manifest["shards"] if s["file"]]
        checksums = {path / s["file"]: s.get(CHECKSUM) for s in manifest["shards"] if s["file"]}
        for f in files:
            if not f.exists():
                raise DataError(f"{f}: listed in {path / MANIFEST} but missing; the dataset is incomplete")
    elif path.suffix == ".h5" and path.exists():
        manifest, files = None, [path]
    else:
        raise DataError(f"{path}: neither a grasp job directory nor a grasps-*.h5 shard")
    keep = set(columns) if columns is not None else None
    parts_c: list[dict] = []
    parts_p: list[dict] = []
    for f in files:
        if verify:
            verify_shard_checksum(f, checksums.get(f))
        cols, params = read_shard(f)
        mask = np.ones(len(cols["grasp_type"]), dtype=bool)
        if grasp_type is not None:
            mask &= np.isin(cols["grasp_type"], sorted(_type_ids(grasp_type)))
        if category is not None:
            cats = [category] if isinstance(category, str) else list(category)
            mask &= np.isin(cols["object_category"], cats)
        if success is not None:
            mask &= cols["success"].astype(bool) == bool(success)
        parts_c.append({k: v[mask] for k, v in cols.items() if keep is None or k in keep})
        parts_p.append({k: v[mask] for k, v in params.items()})
    if not parts_c:
        return GraspTable({}, {}, manifest)
    merged = {k: np.concatenate([p[k] for p in parts_c]) for k in parts_c[0]}
    merged_p = {k: np.concatenate([p[k] for p in parts_p]) for k in parts_p[0]} if parts_p and parts_p[0] else {}
    return GraspTable(merged, merged_p, manifest)
