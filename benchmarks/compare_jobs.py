"""Compare two synthesis job directories array for array (a refactor's before/after check).

    python benchmarks/compare_jobs.py BEFORE_DIR AFTER_DIR [--negated-plan-field target_normals]
        [--atol tactile_depth=1e-6]

Compares the manifests' shard lists (file, round, chunk, rows, successes, per-pair counts), then
every dataset of every shard (root columns and ``params/``): names, dtypes, shapes and values,
exactly (NaN equal to NaN) unless ``--atol NAME=TOL`` allows a float dataset an absolute
tolerance, and the round plans (``plans/round-NN.npz``). Prints one line per difference (with
the largest difference of a float dataset, the count of a bool one) and a summary; exits 1 if
anything differs.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import h5py
import numpy as np


def _datasets(path: Path) -> dict[str, np.ndarray]:
    out = {}
    with h5py.File(path, "r") as fh:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj.asstr()[...] if h5py.check_string_dtype(obj.dtype) else obj[...]
        fh.visititems(visit)
    return out


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype.kind == "f":
        return bool(np.array_equal(a, b, equal_nan=True))
    return bool(np.array_equal(a, b))


def _how_far(a: np.ndarray, b: np.ndarray) -> str:
    """The largest difference of two same-shape float arrays, or how many entries differ."""
    if a.dtype.kind == "f":
        return f", max |diff| {float(np.nanmax(np.abs(a.astype(float) - b.astype(float)), initial=0.0)):.3g}"
    return f", {int(np.sum(a != b))} of {a.size} entries"


def compare(before: Path, after: Path, ignore_plan: set[str], negated_plan: set[str] = frozenset(),
            atol: dict[str, float] | None = None) -> list[str]:
    diffs = []
    atol = atol or {}
    ma, mb = (json.loads((d / "manifest.json").read_text()) for d in (before, after))
    keys = ("file", "round", "chunk", "rows", "success", "counts")
    sa = [{k: s[k] for k in keys} for s in ma["shards"]]
    sb = [{k: s[k] for k in keys} for s in mb["shards"]]
    if sa != sb:
        diffs.append(f"manifest shard lists differ: {len(sa)} vs {len(sb)} entries")
    for k in ("total_rows", "total_success", "counts", "config_hash", "complete"):
        if ma.get(k) != mb.get(k):
            diffs.append(f"manifest {k}: {ma.get(k)!r} vs {mb.get(k)!r}")
    n_arrays = 0
    for s in ma["shards"]:
        if not s["file"]:
            continue
        fa, fb = before / s["file"], after / s["file"]
        if not fb.exists():
            diffs.append(f"{s['file']}: missing after")
            continue
        da, db = _datasets(fa), _datasets(fb)
        if set(da) != set(db):
            diffs.append(f"{s['file']}: datasets only before {sorted(set(da) - set(db))}, only after {sorted(set(db) - set(da))}")
        for name in sorted(set(da) & set(db)):
            n_arrays += 1
            a, b = da[name], db[name]
            if _same(a, b):
                continue
            tol = atol.get(name.rsplit("/", 1)[-1])
            if tol is not None and a.dtype == b.dtype and a.shape == b.shape and a.dtype.kind == "f" \
                    and np.allclose(a, b, rtol=0.0, atol=tol, equal_nan=True):
                continue
            diffs.append(f"{s['file']}/{name}: {a.dtype}{a.shape} vs {b.dtype}{b.shape}"
                         + ("" if a.shape != b.shape else " values differ" + _how_far(a, b)))
    for pa in sorted((before / "plans").glob("round-*.npz")):
        pb = after / "plans" / pa.name
        if not pb.exists():
            diffs.append(f"plans/{pa.name}: missing after")
            continue
        with np.load(pa) as za, np.load(pb) as zb:
            for name in sorted(set(za.files) | set(zb.files)):
                if name == "align" or name in ignore_plan:  # align: stage-1 seconds
                    continue
                if name in negated_plan and name in za.files and name in zb.files:
                    if not _same(-za[name], zb[name]):
                        diffs.append(f"plans/{pa.name}/{name} is not the negated array")
                    continue
                if name not in za.files or name not in zb.files or not _same(za[name], zb[name]):
                    diffs.append(f"plans/{pa.name}/{name} differs")
    print(f"compared {len(sa)} manifest entries, {n_arrays} shard datasets, "
          f"{len(list((before / 'plans').glob('round-*.npz')))} plans: {len(diffs)} differences")
    return diffs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    ap.add_argument("--ignore-plan-field", action="append", default=[],
                    help="a plan array not to compare (repeatable)")
    ap.add_argument("--negated-plan-field", action="append", default=[],
                    help="a plan array whose sign convention changed: after must equal -before (repeatable)")
    ap.add_argument("--atol", action="append", default=[], metavar="NAME=TOL",
                    help="a float shard dataset compared within this absolute tolerance (repeatable)")
    args = ap.parse_args()
    try:
        atol = {k: float(v) for k, v in (item.split("=", 1) for item in args.atol)}
    except ValueError:
        ap.error("--atol takes NAME=TOL, e.g. tactile_depth=1e-6")
    diffs = compare(args.before, args.after, set(args.ignore_plan_field), set(args.negated_plan_field), atol)
    for d in diffs:
        print(d)
    sys.exit(1 if diffs else 0)


if __name__ == "__main__":
    main()
