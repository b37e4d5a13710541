"""Stratified train/val/test splits and the split manifest (JSON).

A split assigns every item (an episode file or a grasp row) to one split name, stratified by a
key per item, by default ``(grasp_type, object_category, operator_id)``: each stratum is
shuffled on its own and cut 80/10/10, so every stratum lands in every split where it has at
least as many items as there are splits. The shuffle of a stratum depends only on the seed and
the stratum's key, so adding items of one stratum never moves items of another.

API::

    splits = stratified_split(keys, fractions=(0.8, 0.1, 0.1), seed=0)   # -> array of "train"|"val"|"test"
    ids, keys = episode_keys("episodes/")          # one id per episode file (its file name)
    ids, keys = grasp_keys("runs/quickstart")      # one id per grasp row ("grasps-00000.h5:17")
    write_split_manifest("splits.json", ids, splits, keys=keys, seed=0)
    manifest = read_split_manifest("splits.json"); manifest.ids("train"); manifest.split_of("ep.h5")

Manifest (``splits.json``)::

    {"format": "dexfactory-splits", "version": 1, "seed": 0, "fractions": {"train": 0.8, ...},
     "stratify_by": ["grasp_type", "object_category", "operator_id"], "source": "...",
     "counts": {"train": n, "val": n, "test": n},
     "strata": [{"key": [...], "train": n, "val": n, "test": n}, ...],
     "splits": {"train": [id, ...], "val": [...], "test": [...]}}
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dexfactory.errors import DataError

SPLIT_NAMES = ("train", "val", "test")
DEFAULT_FRACTIONS = (0.8, 0.1, 0.1)
STRATIFY_BY = ("grasp_type", "object_category", "operator_id")
MANIFEST_NAME = "splits.json"
FORMAT = "dexfactory-splits"
FORMAT_VERSION = 1
#: operator_id of items that no operator recorded (grasp rows, sim episodes).
SIM_OPERATOR = "sim"


def _plain(v):
    """A numpy scalar as the Python value (keys must compare and print the same from any source)."""
    return v.item() if isinstance(v, np.generic) else v


def _key_text(key) -> str:
    """A stable text form of a stratum key (JSON of its items as plain Python values)."""
    return json.dumps([_plain(v) for v in key], default=str)


def _counts(n: int, fractions: np.ndarray) -> np.ndarray:
    """Items per split for a stratum of ``n``: largest remainder of ``n * fractions``, then at least
    one in every split with a positive fraction while ``n`` allows (taken from the largest split)."""
    target = n * fractions
    counts = np.floor(target).astype(int)
    order = np.argsort(-(target - counts), kind="stable")
    counts[order[: n - counts.sum()]] += 1
    positive = np.flatnonzero(fractions > 0)
    if n >= len(positive):
        for s in positive:
            if counts[s] == 0:
                counts[np.argmax(counts)] -= 1
                counts[s] = 1
    return counts


def stratified_split(
    keys: Sequence[tuple],
    fractions: Sequence[float] = DEFAULT_FRACTIONS,
    seed: int = 0,
    names: Sequence[str] = SPLIT_NAMES,
) -> np.ndarray:
    """Assign each item to a split, stratified by its key.

    Args:
      keys: one hashable tuple per item, e.g. ``(grasp_type, object_category, operator_id)``.
      fractions: share of each split (non-negative, summing to 1), in the order of ``names``.
      seed: same seed and keys, same assignment.
      names: split names.

    Returns:
      ``(len(keys),)`` array of split names (str). A stratum of ``n`` items gets
      ``round(n * fraction)`` per split (largest remainder), and at least one item in every
      split with a positive fraction when ``n >= len(names)``; smaller strata fill the splits
      in order (train first).
    """
    fr = np.asarray(fractions, dtype=float)
    if fr.shape != (len(names),) or np.any(fr < 0) or not np.isclose(fr.sum(), 1.0):
        raise DataError(f"split fractions {list(fractions)} for splits {list(names)}: need one non-negative "
                        "fraction per split, summing to 1")
    strata: dict[str, list[int]] = {}
    for i, key in enumerate(keys):
        strata.setdefault(_key_text(tuple(key)), []).append(i)
    out = np.empty(len(keys), dtype=f"<U{max(len(n) for n in names)}")
    for text, members in strata.items():
        digest = int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little")
        rng = np.random.default_rng([int(seed), digest])
        order = np.asarray(members)[rng.permutation(len(members))]
        bounds = np.concatenate([[0], np.cumsum(_counts(len(members), fr))])
        for s, name in enumerate(names):
            out[order[bounds[s] : bounds[s + 1]]] = name
    return out


@dataclass
class SplitManifest:
    """A split manifest read back: ids per split plus how the split was made."""

    splits: dict[str, list[str]]
    seed: int | None = None
    fractions: dict[str, float] = field(default_factory=dict)
    stratify_by: list[str] = field(default_factory=list)
    source: str = ""
    path: Path | None = None

    def ids(self, split: str) -> list[str]:
        """The ids of one split (raises :class:`DataError` for an unknown split name)."""
        if split not in self.splits:
            raise DataError(f"{self.path or 'split manifest'}: no split {split!r}; it has {', '.join(self.splits)}")
        return self.splits[split]

    def split_of(self, item_id: str) -> str | None:
        """The split holding ``item_id`` (None if the manifest does not list it)."""
        for name, ids in self.splits.items():
            if item_id in ids:
                return name
        return None

    def assignment(self) -> dict[str, str]:
        """``{id: split}`` for every listed id."""
        return {i: name for name, ids in self.splits.items() for i in ids}


def write_split_manifest(
    path: str | Path,
    ids: Sequence[str],
    splits: Sequence[str],
    *,
    keys: Sequence[tuple] | None = None,
    seed: int | None = None,
    fractions: Sequence[float] = DEFAULT_FRACTIONS,
    names: Sequence[str] = SPLIT_NAMES,
    stratify_by: Sequence[str] = STRATIFY_BY,
    source: str = "",
) -> Path:
    """Write a split manifest (JSON) atomically (temporary name, then rename).

    Args:
      path: the JSON file to write (a directory gets ``splits.json`` inside it).
      ids: one id per item (episode file name, ``shard:row``).
      splits: the split of each item (from :func:`stratified_split`).
      keys: the stratum key of each item; when given, per-stratum counts are stored too.
      seed, fractions, names, stratify_by, source: how the split was made, for the record.

    Returns:
      The path written.
    """
    path = Path(path)
    if path.is_dir():
        path = path / MANIFEST_NAME
    ids = [str(i) for i in ids]
    splits = [str(s) for s in splits]
    if len(ids) != len(splits):
        raise DataError(f"{path}: {len(ids)} ids but {len(splits)} split assignments")
    if len(set(ids)) != len(ids):
        raise DataError(f"{path}: item ids are not unique; a split manifest needs one id per item")
    unknown = sorted(set(splits) - set(names))
    if unknown:
        raise DataError(f"{path}: split names {unknown} are not among {list(names)}")
    doc: dict = {
        "format": FORMAT, "version": FORMAT_VERSION, "seed": seed,
        "fractions": dict(zip(names, map(float, fractions))), "stratify_by": list(stratify_by), "source": source,
        "counts": {n: splits.count(n) for n in names},
    }
    if keys is not None:
        per: dict[str, dict] = {}
        for key, s in zip(keys, splits):
            text = _key_text(tuple(key))
            row = per.setdefault(text, {"key": json.loads(text), **{n: 0 for n in names}})
            row[s] += 1
        doc["strata"] = [per[k] for k in sorted(per)]
    doc["splits"] = {n: [i for i, s in zip(ids, splits) if s == n] for n in names}
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".partial")
    tmp.write_text(json.dumps(doc, indent=1))
    os.replace(tmp, path)
    return path


def read_split_manifest(path: str | Path) -> SplitManifest:
    """Read a split manifest written by :func:`write_split_manifest` (a directory: its ``splits.json``)."""
    path = Path(path)
    if path.is_dir():
        path = path / MANIFEST_NAME
    try:
        doc = json.loads(path.read_text())
    except FileNotFoundError as exc:
        raise DataError(f"{path}: split manifest missing; write one with `dexfactory split`") from exc
    except ValueError as exc:
        raise DataError(f"{path}: split manifest is not JSON ({exc}); write it again") from exc
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or not isinstance(doc.get("splits"), dict):
        raise DataError(f"{path}: not a dexfactory split manifest (needs format {FORMAT!r} and 'splits')")
    return SplitManifest(splits={k: list(v) for k, v in doc["splits"].items()}, seed=doc.get("seed"),
                         fractions=doc.get("fractions", {}), stratify_by=doc.get("stratify_by", []),
                         source=doc.get("source", ""), path=path)


def episode_keys(directory: str | Path, by: Sequence[str] = STRATIFY_BY) -> tuple[list[str], list[tuple]]:
    """Ids (file names) and stratum keys of the complete episodes of a directory.

    Args:
      directory: an episode directory (``*.h5`` with ``/metadata``).
      by: metadata fields forming the key; a missing ``operator_id`` reads as ``"sim"``.

    Returns:
      ``(ids, keys)``, sorted by file name.
    """
    from dexfactory.data.episodes import list_episodes, read_metadata

    ids, keys = [], []
    for p in list_episodes(directory):
        meta = read_metadata(p)
        ids.append(p.name)
        keys.append(tuple(meta.get(k, SIM_OPERATOR if k == "operator_id" else None) for k in by))
    if not ids:
        raise DataError(f"{directory}: no complete episodes (*.h5) to split")
    return ids, keys


def grasp_keys(path: str | Path, by: Sequence[str] = STRATIFY_BY, *, success: bool | None = True
               ) -> tuple[list[str], list[tuple]]:
    """Ids (``<shard file>:<row>``) and stratum keys of the grasp rows of a job or shard.

    Args:
      path: a synthesis job directory (its manifest's shards) or one ``grasps-*.h5``.
      by: grasp columns forming the key; ``operator_id`` (not a grasp column) reads as ``"sim"``.
      success: keep only rows with this nominal label (None: every row).

    Returns:
      ``(ids, keys)`` in shard and row order.
    """
    from dexfactory.data.shards import load_manifest, read_shard

    path = Path(path)
    files = ([path / s["file"] for s in load_manifest(path)["shards"] if s["file"]] if path.is_dir() else [path])
    ids, keys = [], []
    for f in files:
        cols, _ = read_shard(f)
        missing = [k for k in by if k != "operator_id" and k not in cols]
        if missing:
            raise DataError(f"{f}: grasp shard lacks columns {missing} to stratify by")
        rows = np.arange(len(cols["grasp_type"]))
        if success is not None:
            rows = rows[cols["success"].astype(bool) == success]
        for r in rows:
            ids.append(f"{f.name}:{r}")
            keys.append(tuple(SIM_OPERATOR if k == "operator_id" else _plain(cols[k][r]) for k in by))
    return ids, keys


def split_directory(path: str | Path, out: str | Path | None = None, *, fractions: Sequence[float] = DEFAULT_FRACTIONS,
                    seed: int = 0, by: Sequence[str] = STRATIFY_BY) -> Path:
    """Split an episode directory or a grasp job and write its manifest (default ``<path>/splits.json``).

    Args:
      path: an episode directory, a synthesis job directory (has ``manifest.json``) or one shard.
      out: the manifest to write.
      fractions, seed, by: as :func:`stratified_split`.

    Returns:
      The manifest path.
    """
    from dexfactory.data.shards import MANIFEST

    path = Path(path)
    is_job = (path / MANIFEST).exists() if path.is_dir() else path.suffix == ".h5"
    ids, keys = grasp_keys(path, by) if is_job else episode_keys(path, by)
    splits = stratified_split(keys, fractions, seed)
    out = Path(out) if out else (path if path.is_dir() else path.parent) / MANIFEST_NAME
    return write_split_manifest(out, ids, splits, keys=keys, seed=seed, fractions=fractions, stratify_by=by,
                                source=f"{'grasps' if is_job else 'episodes'}:{path}")
