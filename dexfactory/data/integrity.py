"""Run integrity: shard checksums, the checks of ``dexfactory check``, and the guard against
merging runs that do not belong together.

A shard's checksum is the sha256 of its file bytes, taken when the shard is finalised
(``ShardStore.append`` records it in the shard's manifest entry as ``sha256``). :func:`check_run`
re-reads a job directory and reports every problem it finds as a :class:`Problem` naming the
shard or field and the fix: checksums, the declared grasp-record schema
(:mod:`dexfactory.data.record`), row counts against the manifest, the manifest's own totals, and
exact duplicate rows (:func:`duplicate_rows`).
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dexfactory.data.record import COLUMNS, REQUIRED, STRING, check_record
from dexfactory.errors import DataError

CHECKSUM = "sha256"  # the manifest key of a shard's checksum, and the hash it names

# What identifies a grasp: two rows equal on these are the same grasp written twice.
IDENTITY = ("hand", "object_id", "object_scale", "grasp_type", "template_id", "seed", "root_pos", "root_quat")
# Root poses are compared on a grid this fine (metres; quaternion components): a stored float32
# pose keeps ~1e-7 relative, and two candidates closer than this are one grasp for any consumer.
POSE_RESOLUTION = 1e-5


def file_sha256(path: str | Path, block: int = 1 << 20) -> str:
    """sha256 of a file's bytes (read in blocks, so a large shard is never held whole).

    Args:
      path: the file.
      block: bytes read at a time.

    Returns:
      The hex digest.
    """
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        while chunk := fh.read(block):
            digest.update(chunk)
    return digest.hexdigest()


def verify_shard_checksum(path: str | Path, expected: str | None) -> None:
    """Raise if the shard's bytes do not hash to ``expected`` (None: nothing recorded, no check).

    Args:
      path: the shard file.
      expected: the hex digest recorded in the manifest, or None.

    Raises:
      DataError: the file is missing or its sha256 differs.
    """
    if expected is None:
        return
    path = Path(path)
    if not path.exists():
        raise DataError(f"{path}: listed in the manifest but missing; restore it, or rerun the job into a new --out")
    actual = file_sha256(path)
    if actual != expected:
        raise DataError(f"{path}: sha256 {actual[:12]}… differs from the manifest's {expected[:12]}… (the file changed "
                        f"or was corrupted after the job wrote it); restore it, or rerun the job into a new --out")


def _identity_keys(columns: Mapping[str, np.ndarray]) -> list[tuple]:
    n = len(columns["grasp_type"])
    parts = []
    for name in IDENTITY:
        if name not in columns:
            continue
        arr = np.asarray(columns[name])
        if name in ("root_pos", "root_quat"):
            arr = np.round(arr.astype(np.float64) / POSE_RESOLUTION).astype(np.int64)
        parts.append([tuple(r) for r in arr.reshape(n, -1).tolist()])
    return list(zip(*parts)) if parts else [() for _ in range(n)]


def duplicate_rows(columns: Mapping[str, np.ndarray]) -> np.ndarray:
    """Rows that repeat an earlier row on the identifying columns (:data:`IDENTITY`, the root pose
    on a :data:`POSE_RESOLUTION` grid).

    Args:
      columns: record columns over rows (several shards concatenated, or one).

    Returns:
      Indices of the repeats (the first occurrence of each grasp is not listed).
    """
    seen: set = set()
    out = []
    for i, key in enumerate(_identity_keys(columns)):
        if key in seen:
            out.append(i)
        seen.add(key)
    return np.array(out, dtype=int)


# ---------------------------------------------------------------------------------------------
# dexfactory check


@dataclass(frozen=True)
class Problem:
    """One finding of :func:`check_run`.

    Attributes:
      where: the shard file, manifest field or column at fault.
      what: what is wrong.
      fix: what to do about it.
      severity: ``"error"`` (the run is not trustworthy) or ``"warning"``.
    """

    where: str
    what: str
    fix: str
    severity: str = "error"

    def __str__(self) -> str:
        return f"{self.severity}: {self.where}: {self.what}; {self.fix}"


@dataclass
class RunCheck:
    """What :func:`check_run` found in one job directory."""

    path: Path
    problems: list[Problem] = field(default_factory=list)
    shards: int = 0
    rows: int = 0
    success: int = 0
    verified: int = 0  # shards whose checksum matched
    duplicates: int = 0

    @property
    def errors(self) -> list[Problem]:
        return [p for p in self.problems if p.severity == "error"]

    @property
    def ok(self) -> bool:
        """No errors (warnings allowed)."""
        return not self.errors

    def add(self, where: str, what: str, fix: str, severity: str = "error") -> None:
        self.problems.append(Problem(where, what, fix, severity))


RERUN = "restore it from a copy, or rerun the job into a new --out"


def _check_schema(result: RunCheck, name: str, cols: dict, dims: dict) -> None:
    """Declared columns, their dtypes and ranks, and one trailing shape per column across shards."""
    for col in sorted(set(cols) - set(COLUMNS)):
        result.add(f"{name}: column {col}", "not in the grasp record (dexfactory/data/record.py)",
                   "declare it in RECORD or drop it from the shard")
    for col in REQUIRED:
        if col not in cols:
            result.add(f"{name}: column {col}", "required by the grasp record but missing", RERUN)
    for col, arr in cols.items():
        spec = COLUMNS.get(col)
        if spec is None:
            continue
        want = np.dtype(str) if spec.dtype == STRING else np.dtype(spec.dtype)
        if (spec.dtype == STRING) != (arr.dtype.kind == "U") or (spec.dtype != STRING and arr.dtype != want):
            result.add(f"{name}: column {col}", f"dtype {arr.dtype}, the record declares {spec.dtype}", RERUN)
        if arr.ndim != spec.rank + 1:
            result.add(f"{name}: column {col}", f"{arr.ndim} axes, the record declares {spec.rank + 1} "
                       f"(rows, {', '.join(map(str, spec.shape))})", RERUN)
            continue
        first = dims.setdefault(col, (arr.shape[1:], name))
        if first[0] != arr.shape[1:]:
            result.add(f"{name}: column {col}", f"trailing shape {arr.shape[1:]} differs from {first[0]} in {first[1]}",
                       "shards of one run come from one hand and config; do not mix shards of different runs")
    try:
        check_record({k: v for k, v in cols.items() if k in COLUMNS})
    except DataError as exc:
        if "row counts" in str(exc):
            result.add(name, str(exc).split(": ", 1)[-1], RERUN)


def check_run(path: str | Path, *, duplicates: bool = True) -> RunCheck:
    """Verify a synthesis job directory: shard checksums, the declared grasp-record schema, row
    counts against the manifest, the manifest's own totals and hash, duplicate rows. A manifest
    too damaged to walk is reported as one problem, not an exception from inside.

    Args:
      path: the job directory (its ``manifest.json`` lists the shards).
      duplicates: also look for exact duplicate rows (:func:`duplicate_rows`) across the run.

    Returns:
      A :class:`RunCheck`; each problem names the shard or field and the fix.

    Raises:
      DataError: there is no readable manifest at all (nothing else can be checked).
    """
    try:
        return _check_run(path, duplicates=duplicates)
    except (KeyError, TypeError, AttributeError, ValueError) as exc:
        result = RunCheck(path=Path(path))
        result.add(f"{Path(path) / 'manifest.json'}", f"malformed ({type(exc).__name__}: {exc})",
                   "the manifest was edited or damaged; restore it, or rerun the job into a new --out")
        return result


def _check_run(path: str | Path, *, duplicates: bool = True) -> RunCheck:
    """:func:`check_run`'s checks: checksums, schema, row counts, manifest, duplicate rows."""
    from dexfactory.data.shards import MANIFEST, _count_pairs, _merge_counts, config_hash, load_manifest, read_shard

    path = Path(path)
    manifest = load_manifest(path)
    result = RunCheck(path=path)
    mpath = str(path / MANIFEST)
    shards = manifest.get("shards")
    if not isinstance(shards, list):
        result.add(f"{mpath}: shards", "missing or not a list", "the manifest is damaged; rerun the job into a new --out")
        return result
    config = manifest.get("config")
    if isinstance(config, dict) and manifest.get("config_hash") != config_hash(config):
        result.add(f"{mpath}: config_hash", "does not match the hash of the manifest's config (one of them was edited)",
                   "restore the manifest; a resume trusts this hash")
    seen_chunks: dict = {}
    seen_files: dict = {}
    no_checksum = []
    keys: list[dict] = []
    dims: dict = {}
    for k, entry in enumerate(shards):
        where = f"{mpath}: shards[{k}]"
        if not isinstance(entry, dict):
            result.add(where, f"not a shard entry ({entry!r})", "restore the manifest, or rerun the job into a new --out")
            continue
        chunk = (entry.get("round"), entry.get("chunk"))
        if chunk in seen_chunks:
            result.add(where, f"round {chunk[0]} chunk {chunk[1]} is listed twice (also shards[{seen_chunks[chunk]}])",
                       "the job stored one chunk twice; rerun the job into a new --out")
        seen_chunks.setdefault(chunk, k)
        name = entry.get("file")
        if name is None:
            if entry.get("rows", 0):
                result.add(where, f"lists {entry['rows']} rows but no file", RERUN)
            continue
        if name in seen_files:
            result.add(where, f"file {name} is listed twice (also shards[{seen_files[name]}])", RERUN)
            continue
        seen_files[name] = k
        shard = path / name
        result.shards += 1
        if not shard.exists():
            result.add(str(shard), f"listed in the manifest (shards[{k}], {entry.get('rows')} rows) but missing", RERUN)
            continue
        expected = entry.get(CHECKSUM)
        if expected is None:
            no_checksum.append(name)
        else:
            actual = file_sha256(shard)
            if actual != expected:
                result.add(str(shard), f"sha256 {actual[:12]}… differs from the manifest's {expected[:12]}… "
                           "(the file changed or was corrupted after it was written)", RERUN)
                continue
            result.verified += 1
        try:
            cols, params = read_shard(shard)
        except DataError as exc:
            result.add(str(shard), f"unreadable ({str(exc).split(': ', 1)[-1]})", RERUN)
            continue
        _check_schema(result, str(shard), cols, dims)
        n = len(cols["grasp_type"]) if "grasp_type" in cols else 0
        if n != entry.get("rows"):
            result.add(str(shard), f"holds {n} rows, the manifest (shards[{k}].rows) says {entry.get('rows')}", RERUN)
        if "success" in cols and int(np.sum(cols["success"])) != entry.get("success"):
            result.add(str(shard), f"holds {int(np.sum(cols['success']))} successes, the manifest (shards[{k}].success) "
                       f"says {entry.get('success')}", RERUN)
        if all(c in cols for c in ("grasp_type", "object_category", "success")):
            if _count_pairs(cols["grasp_type"], cols["object_category"], cols["success"]) != entry.get("counts"):
                result.add(str(shard), f"per (grasp_type, object_category) counts differ from shards[{k}].counts", RERUN)
        result.rows += n
        result.success += int(np.sum(cols.get("success", 0)))
        if duplicates and "grasp_type" in cols:
            keys.append({c: cols[c] for c in IDENTITY if c in cols})
    if no_checksum:
        result.add(mpath, f"no checksums recorded for {len(no_checksum)} of {result.shards} shards (written before "
                   f"dexfactory recorded shard checksums, code_version {manifest.get('code_version') or 'unknown'})",
                   "byte-level corruption of those shards cannot be detected; rerun the job to get checksums",
                   severity="warning")
    shards = [s for s in shards if isinstance(s, dict)]
    for field_, value in (("total_rows", sum(s.get("rows", 0) for s in shards)),
                          ("total_success", sum(s.get("success", 0) for s in shards))):
        if manifest.get(field_) != value:
            result.add(f"{mpath}: {field_}", f"is {manifest.get(field_)}, its shards list {value}",
                       "the manifest is inconsistent; restore it, or rerun the job into a new --out")
    if manifest.get("counts") != _merge_counts(s.get("counts", []) for s in shards):
        result.add(f"{mpath}: counts", "differ from the sum of the shards' counts",
                   "the manifest is inconsistent; restore it, or rerun the job into a new --out")
    listed = set(seen_files)
    for stray in sorted(p.name for p in path.glob("grasps-*.h5") if p.name not in listed):
        result.add(str(path / stray), "a shard file the manifest does not list (readers ignore it)",
                   "delete it, or resume the job (which deletes it)", severity="warning")
    if keys:
        merged = {c: np.concatenate([k[c] for k in keys]) for c in keys[0] if all(c in k for k in keys)}
        dup = duplicate_rows(merged)
        result.duplicates = len(dup)
        if len(dup):
            ids = merged.get("object_id", np.array([""] * len(merged["grasp_type"])))
            examples = ", ".join(f"row {i} ({ids[i]}, type {int(merged['grasp_type'][i])})" for i in dup[:3])
            result.add(f"{path}: rows", f"{len(dup)} rows repeat another row's {', '.join(IDENTITY)} "
                       f"(root pose to {POSE_RESOLUTION:g}): {examples}{' …' if len(dup) > 3 else ''}",
                       "drop them when reading (dexfactory.data.integrity.duplicate_rows), or regenerate the run with "
                       "a dexfactory that writes no duplicates")
    return result


# ---------------------------------------------------------------------------------------------
# merging runs


def check_mergeable(manifests: Iterable[tuple[str, Mapping]], hands: Mapping[str, set] | None = None) -> None:
    """Refuse to combine runs of different hands or configs.

    Args:
      manifests: ``(path, manifest)`` of each run.
      hands: ``path -> hands in its rows`` where known (a manifest's config may not name it).

    Raises:
      DataError: the runs' hands or config hashes differ; the message names each run's.
    """
    manifests = list(manifests)
    if len(manifests) < 2:
        return
    hands = dict(hands or {})

    def hand_of(p, m):
        found = hands.get(p) or ({(m.get("config") or {}).get("hand")} - {None})
        return ",".join(sorted(map(str, found))) or "?"

    by_hand = {p: hand_of(p, m) for p, m in manifests}
    if len(set(by_hand.values())) > 1:
        raise DataError("these runs are of different hands and cannot be combined: "
                        + "; ".join(f"{p}: {h}" for p, h in by_hand.items())
                        + ". Read each hand's runs separately")
    digests = {p: m.get("config_hash") for p, m in manifests}
    if len(set(digests.values())) > 1:
        ref_path, ref = manifests[0]
        lines = []
        for p, m in manifests[1:]:
            a, b = ref.get("config") or {}, m.get("config") or {}
            changed = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
            if m.get("config_hash") != ref.get("config_hash"):
                lines.append(f"{p} differs from {ref_path} in {', '.join(changed) or 'its config hash'}")
        raise DataError("these runs come from different job configs and cannot be combined as one run: "
                        + "; ".join(lines) + ". Combine runs of one config (resume one job into one --out), or read "
                        "each run separately")
