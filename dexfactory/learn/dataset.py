"""Training rows for the grasp generator, read through ``dexfactory.data.open_grasps`` by column name.

Anything that yields a :class:`~dexfactory.data.GraspTable` (or a mapping) with the columns in
:data:`COLUMNS` becomes a :class:`GraspSet` through :func:`grasp_set_from_table`.
:func:`load_grasp_set` reads a synthesis job directory, one grasp shard, or a hybrid build
(``dexfactory mix`` output, :func:`load_hybrid_grasp_set`): its sim grasps and the real-side
trials that replayed a grasp, each row weighted as the hybrid's per-type sim/real shares say.
"""

from __future__ import annotations

import json
import zlib
from collections import Counter
from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from dexfactory.data import open_grasps
from dexfactory.errors import DataError

# The grasp-record columns the generator reads (DESIGN.md "Grasp record"); nothing else.
COLUMNS = ("hand", "object_id", "object_scale", "grasp_type", "root_pos", "root_quat",
           "pregrasp_q", "grasp_q", "squeeze_q", "success")
# Positions (points, root) enter the network in this unit, so typical values are O(1).
LENGTH_UNIT = 0.1  # m


@dataclass(frozen=True)
class GraspSet:
    """N grasps of one hand, in the object frame, with the object each was made on.

    ``object_ids`` lists the distinct objects; ``row_object`` indexes it per row.
    """

    hand: str
    object_set: str
    object_ids: tuple[str, ...]
    row_object: np.ndarray  # (N,) int
    object_scale: np.ndarray  # (N,)
    grasp_type: np.ndarray  # (N,) Feix id
    root_pos: np.ndarray  # (N, 3) m
    root_quat: np.ndarray  # (N, 4) wxyz
    pregrasp_q: np.ndarray  # (N, dof)
    grasp_q: np.ndarray
    squeeze_q: np.ndarray
    # A hybrid build's rows also carry these (None for a synthesis job: rows drawn uniformly).
    weight: np.ndarray | None = None  # (N,) sampling probability of each row (sums to 1)
    source: np.ndarray | None = None  # (N,) "sim" | "real"
    sample_id: np.ndarray | None = None  # (N,) the hybrid's sample id (its provenance is in samples.parquet)

    def __len__(self) -> int:
        return len(self.grasp_type)

    @property
    def types(self) -> list[int]:
        """The Feix ids present, sorted."""
        return sorted(int(t) for t in np.unique(self.grasp_type))

    def select(self, mask) -> "GraspSet":
        """Rows by boolean mask or index array (the object list is kept)."""
        per_row = {f.name: getattr(self, f.name)[mask] for f in fields(self) if isinstance(getattr(self, f.name), np.ndarray)}
        return replace(self, **per_row)

    @property
    def sources(self) -> dict[str, int] | None:
        """Rows per source (``{"sim": n, "real": m}``) of a hybrid set, else None."""
        return None if self.source is None else {str(k): int(v) for k, v in sorted(Counter(self.source.tolist()).items())}

    def objects_mask(self, ids) -> np.ndarray:
        """Rows made on any of the object ids ``ids``."""
        wanted = [i for i, o in enumerate(self.object_ids) if o in set(ids)]
        return np.isin(self.row_object, wanted)


def grasp_set_from_table(table, *, object_set: str, source: str = "grasps") -> GraspSet:
    """A :class:`GraspSet` from a ``GraspTable`` (or any mapping of column name -> array).

    Raises:
      DataError: a column is missing, the rows mix hands, or there are no rows.
    """
    missing = [c for c in COLUMNS if c not in table]
    if missing:
        raise DataError(f"{source}: grasp columns {', '.join(missing)} missing; the generator needs {', '.join(COLUMNS)}")
    if len(table["grasp_type"]) == 0:
        raise DataError(f"{source}: no grasps to train on (with success_only, no grasp passed validation); "
                        "synthesise more or pass success_only: false")
    hands = np.unique(np.asarray(table["hand"]).astype(str))
    if len(hands) != 1:
        raise DataError(f"{source}: grasps of several hands ({', '.join(hands)}); train one generator per hand")
    ids, row_object = np.unique(np.asarray(table["object_id"]).astype(str), return_inverse=True)
    f = lambda k: np.asarray(table[k], dtype=np.float64)  # noqa: E731
    return GraspSet(hand=str(hands[0]), object_set=object_set, object_ids=tuple(str(i) for i in ids),
                    row_object=row_object.astype(np.int32), object_scale=f("object_scale"),
                    grasp_type=np.asarray(table["grasp_type"]).astype(np.int32), root_pos=f("root_pos"),
                    root_quat=f("root_quat"), pregrasp_q=f("pregrasp_q"), grasp_q=f("grasp_q"), squeeze_q=f("squeeze_q"))


def data_kind(path: str | Path) -> str:
    """What ``path`` holds for training: ``"job"`` (a synthesis job or one grasp shard) or
    ``"hybrid"`` (a ``dexfactory mix`` build).

    Raises:
      DataError: anything else (a transfer or collection directory, a missing path), naming the fix.
    """
    p = Path(path)
    if p.is_file() and p.suffix == ".h5":
        return "job"
    if p.is_dir():
        from dexfactory.mix.hybrid import MANIFEST  # noqa: PLC0415

        if (p / MANIFEST).exists():
            return "hybrid"
        if (p / "manifest.json").exists() or any(p.glob("grasps-*.h5")):
            return "job"
        if (p / "trials.jsonl").exists() or (p / "qa_report.json").exists() or (p / "episodes").is_dir():
            raise DataError(f"{p}: trials/episodes, not a training set; build a hybrid from it first "
                            f"(`dexfactory mix --sim JOB --real {p} --out HYBRID`) and pass --data HYBRID")
    raise DataError(f"{p}: not a grasp set the generator reads; pass a synthesis job directory, one grasps-*.h5 "
                    f"shard, or a hybrid build (a `dexfactory mix` --out with hybrid.json)")


def load_grasp_set(path: str | Path, *, objects: str | None = None, success_only: bool = True,
                   split: str = "train") -> GraspSet:
    """Read a synthesis job directory, one ``grasps-*.h5`` shard, or a hybrid build as training rows.

    Args:
      path: job directory with ``manifest.json``, one shard, or a ``dexfactory mix`` output.
      objects: the object set the rows' ``object_id`` come from; default the job's config
        (``household`` for a lone shard).
      success_only: keep only grasps that passed the six-direction test (a hybrid's real rows:
        that held on the station).
      split: a hybrid's split to read (train | val | test | all); ignored for a job.

    Returns:
      The rows as a :class:`GraspSet` (a hybrid's with ``weight``, ``source``, ``sample_id``).
    """
    if data_kind(path) == "hybrid":
        return load_hybrid_grasp_set(path, objects=objects, success_only=success_only, split=split)
    table = open_grasps(path, success=True if success_only else None, columns=COLUMNS)
    if objects is None:
        objects = _job_objects(table)
    return grasp_set_from_table(table, object_set=objects, source=str(path))


def _job_objects(table) -> str:
    return str(((table.manifest or {}).get("config") or {}).get("objects") or "household")


def hybrid_grasp_rows(rows: list[dict]) -> tuple[list[tuple[dict, str, int, bool]], int]:
    """The hybrid sample rows that carry a grasp pose, as (row, job, job row, label), and how many do not.

    A sim row is a job's grasp (label: validated in sim); a real row carries one when it is a
    transfer trial, whose episode replayed a job's grasp (``sim_source`` ``job#row`` in its
    provenance; label: held on the station). A teleoperated demo has no grasp in the object
    frame to learn from and is counted as skipped.
    """
    out, skipped = [], 0
    for r in rows:
        if r["source"] == "sim":
            out.append((r, r["path"], int(r["row"]), bool(r["success"])))
            continue
        src = str(json.loads(r["provenance"] or "{}").get("sim_source") or "")
        job, _, row = src.rpartition("#")
        if not job or not row.isdigit():
            skipped += 1
            continue
        out.append((r, job, int(row), bool(r["success"])))
    return out, skipped


def load_hybrid_grasp_set(path: str | Path, *, objects: str | None = None, success_only: bool = True,
                          split: str = "train") -> GraspSet:
    """A hybrid build's grasps as weighted training rows.

    Each type keeps its share of the hybrid, and within a type sim and real rows keep the
    hybrid's sim/real weights (``hybrid.json`` "weights"), spread evenly over the rows kept; a
    type whose rows of one source all drop out (``success_only``, teleop demos) gives that
    source's share to the other. Grasp columns are read from the jobs the rows point into.

    Args:
      path: a ``dexfactory mix`` output directory.
      objects: object set of the rows' ids [the jobs' own].
      success_only: keep sim grasps that validated and real trials that held.
      split: the hybrid's split (train | val | test | all).

    Returns:
      A :class:`GraspSet` with ``weight`` (sums to 1), ``source`` and ``sample_id`` per row.

    Raises:
      DataError: an unknown split, a job a row points to is gone, the rows mix object sets, or
        no row is left to train on.
    """
    from dexfactory.mix.hybrid import HybridSampler  # noqa: PLC0415

    hyb = HybridSampler.open(path)
    splits = sorted({r["split"] for r in hyb.rows})
    if split != "all" and split not in splits:
        raise DataError(f"{path}: hybrid split {split!r} not in the build (splits: {', '.join(splits)}, or 'all'); "
                        f"set train.hybrid_split")
    rows = [r for r in hyb.rows if split == "all" or r["split"] == split]
    picked, no_pose = hybrid_grasp_rows(rows)
    if success_only:
        picked = [p for p in picked if p[3]]
    if not picked:
        raise DataError(f"{path}: no grasps to train on in split {split!r} ({len(rows)} samples, {no_pose} real demos "
                        f"without a grasp pose{', success_only drops the failed ones' if success_only else ''}); "
                        f"build the hybrid with sim jobs or transfer trials, or pass success_only: false")
    by_job: dict[str, list[int]] = {}
    for _, job, row, _ in picked:
        by_job.setdefault(job, []).append(row)
    cols: dict[str, list] = {c: [] for c in COLUMNS}
    where: dict[tuple[str, int], int] = {}
    sets = set()
    for job, idx in by_job.items():
        if not Path(job).exists():
            raise DataError(f"{path}: samples point into {job}, which is gone; rebuild the hybrid (`dexfactory mix`)")
        table = open_grasps(job, columns=COLUMNS)
        sets.add(_job_objects(table))
        uniq = sorted(set(idx))
        sel = table.select(np.asarray(uniq))
        for c in COLUMNS:
            cols[c].append(np.asarray(sel[c]))
        base = sum(len(v) for v in cols["grasp_type"][:-1])
        where.update({(job, r): base + k for k, r in enumerate(uniq)})
    if objects is None:
        if len(sets) > 1:
            raise DataError(f"{path}: the hybrid's jobs use different object sets ({', '.join(sorted(sets))}); "
                            f"pass train.objects")
        objects = sets.pop()
    table = {c: np.concatenate(v) for c, v in cols.items()}
    order = np.array([where[(job, row)] for _, job, row, _ in picked])
    gs = grasp_set_from_table({c: v[order] for c, v in table.items()}, object_set=objects, source=str(path))
    source = np.array([p[0]["source"] for p in picked])
    return replace(gs, weight=hybrid_row_weights(hyb.manifest, gs.grasp_type, source), source=source,
                   sample_id=np.array([p[0]["sample_id"] for p in picked]))


def hybrid_row_weights(manifest: dict, grasp_type: np.ndarray, source: np.ndarray) -> np.ndarray:
    """Per-row sampling probabilities from a hybrid manifest's per-type shares (see
    :func:`load_hybrid_grasp_set`)."""
    weights = manifest["weights"]
    w = np.zeros(len(grasp_type))
    for t in np.unique(grasp_type):
        wt = weights[str(int(t))]
        in_t = grasp_type == t
        present = {s for s in ("sim", "real") if np.any(in_t & (source == s))}
        for s in present:
            share = wt[s] if len(present) == 2 else 1.0
            m = in_t & (source == s)
            w[m] = wt["type_share"] * share / m.sum()
    return w / w.sum()


def object_points(objs, n: int, seed: int) -> np.ndarray:
    """Unit-scale surface samples of each object: ``(len(objs), n, 6)`` points (in
    :data:`LENGTH_UNIT`) and outward normals, one generator per object index so a set's
    clouds do not depend on which other objects it holds."""
    out = np.zeros((len(objs), n, 6), dtype=np.float32)
    for i, obj in enumerate(objs):
        pts, nrm = obj.surface_samples(n, np.random.default_rng([seed, zlib.crc32(obj.id.encode())]))
        out[i, :, :3], out[i, :, 3:] = pts / LENGTH_UNIT, nrm
    return out


def quat_to_rot6(quat: np.ndarray) -> np.ndarray:
    """wxyz quaternions (N, 4) -> the first two columns of the rotation matrix (N, 6): a
    continuous rotation code, unlike quaternions (q and -q) or Euler angles."""
    mat = Rotation.from_quat(np.asarray(quat)[:, [1, 2, 3, 0]]).as_matrix()
    return mat[:, :, :2].transpose(0, 2, 1).reshape(-1, 6)


def rot6_to_quat(rot6: np.ndarray) -> np.ndarray:
    """Inverse of :func:`quat_to_rot6` for any (N, 6) (Gram-Schmidt onto a rotation), wxyz."""
    a, b = np.asarray(rot6, dtype=np.float64)[:, :3], np.asarray(rot6, dtype=np.float64)[:, 3:]
    x = a / np.maximum(np.linalg.norm(a, axis=1, keepdims=True), 1e-9)
    b = b - (x * b).sum(1, keepdims=True) * x
    y = b / np.maximum(np.linalg.norm(b, axis=1, keepdims=True), 1e-9)
    mat = np.stack([x, y, np.cross(x, y)], axis=2)
    q = Rotation.from_matrix(mat).as_quat()[:, [3, 0, 1, 2]]
    return q * np.where(q[:, :1] < 0, -1.0, 1.0)


def encode_targets(gs: GraspSet, hand) -> tuple[np.ndarray, np.ndarray]:
    """Network targets: root pose (N, 9) = position in :data:`LENGTH_UNIT` + rot6, and the
    three joint configurations normalised to [-1, 1] by the hand's bounds, (N, 3 dof)."""
    pose = np.concatenate([gs.root_pos / LENGTH_UNIT, quat_to_rot6(gs.root_quat)], axis=1)
    joints = np.concatenate([hand.normalize(gs.pregrasp_q), hand.normalize(gs.grasp_q), hand.normalize(gs.squeeze_q)], axis=1)
    return pose.astype(np.float32), joints.astype(np.float32)


def decode_outputs(pose: np.ndarray, joints: np.ndarray, hand) -> dict[str, np.ndarray]:
    """Inverse of :func:`encode_targets`: root_pos, root_quat, pregrasp_q, grasp_q, squeeze_q;
    joints clipped to the hand's joint limits."""
    d = hand.dof
    q = [np.clip(hand.denormalize(np.asarray(joints)[:, i * d:(i + 1) * d]), hand.lower, hand.upper) for i in range(3)]
    return {"root_pos": np.asarray(pose, dtype=np.float64)[:, :3] * LENGTH_UNIT, "root_quat": rot6_to_quat(np.asarray(pose)[:, 3:9]),
            "pregrasp_q": q[0], "grasp_q": q[1], "squeeze_q": q[2]}
