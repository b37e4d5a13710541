"""Training rows for the grasp generator, read through ``dexfactory.data.open_grasps`` by column name.

The interface is deliberately small so that another source (a hybrid dataset's manifest) can
plug in: anything that yields a :class:`~dexfactory.data.GraspTable` with the columns in
:data:`COLUMNS` becomes a :class:`GraspSet` through :func:`grasp_set_from_table`. Today
:func:`load_grasp_set` reads a synthesis job directory or one grasp shard.
"""

from __future__ import annotations

import zlib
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


def load_grasp_set(path: str | Path, *, objects: str | None = None, success_only: bool = True) -> GraspSet:
    """Read a synthesis job directory (or one ``grasps-*.h5`` shard) as training rows.

    Args:
      path: job directory with ``manifest.json``, or one shard.
      objects: the object set the rows' ``object_id`` come from; default the job's config
        (``household`` for a lone shard).
      success_only: keep only grasps that passed the six-direction test.

    Returns:
      The rows as a :class:`GraspSet`.
    """
    table = open_grasps(path, success=True if success_only else None, columns=COLUMNS)
    if objects is None:
        objects = str(((table.manifest or {}).get("config") or {}).get("objects") or "household")
    return grasp_set_from_table(table, object_set=objects, source=str(path))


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
