"""The grasp record: the one declared schema of a grasp shard's columns, its builder, and the
columnar grasp container every stage passes around (DESIGN.md "Grasp record").

A shard holds N rows; every column is an array whose first axis is the row. The trailing shape
of a column is written in these symbols:

- ``dof``: the hand's joint count (``hand.yaml`` order);
- ``C``: measured contacts per grasp, padded (``synth.refine.MAX_CONTACTS``);
- ``S``, ``H``, ``W``: tactile sensors (one per instrumented fingertip) and the pad grid
  (``tactile.TactileConfig``); ``(0, 0, 0)`` when the job ran without tactile;
- ``K``: randomised validation replicas per grasp.

Frames: poses and joint vectors are in the object frame (the hand root relative to the
object); measured contacts are in the hand root frame.

Contact normals, one convention everywhere: **a contact normal is the unit vector from the
hand into the object** at the contact (the object's inward surface normal there, the direction
a finger pushes). Templates (``Contact.normal``), stage 1's contact normals, stage 2's spring
targets, the contact-force QP and Q1 (``validate.metrics``) and the stored ``contact_normal``
column all use it. Only the signed-distance gradient of a part (``scene``) points outward; a
function that turns one into a contact normal negates it.

To add a column: declare it in :data:`RECORD` below (name, dtype, shape, units, meaning) and
give it a value where the synthesis job assembles its rows (``synth/rows.py``). A column that is
not declared here cannot be written (:func:`build_record` and ``write_shard`` raise).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from dexfactory.errors import DataError, DexfactoryError

STRING = "str"  # variable-length UTF-8 strings in HDF5, numpy ``str`` when read


@dataclass(frozen=True)
class Column:
    """One column of the grasp record.

    Attributes:
      name: the HDF5 dataset name.
      dtype: numpy dtype of the stored array (``"str"`` for strings).
      shape: trailing shape after the row axis: ints, or the symbols of the module doc.
      units: SI units, or ``""`` for labels, counts and masks.
      meaning: what the value is.
      required: every shard has it. The optional ones are written by the synthesis job (template
        growth reads them) but shards written by other tools, or by older code, may lack them.
    """

    name: str
    dtype: str
    shape: tuple
    units: str
    meaning: str
    required: bool = True

    @property
    def rank(self) -> int:
        """Number of trailing axes after the row axis."""
        return len(self.shape)


RECORD: tuple[Column, ...] = (
    # what was grasped
    Column("hand", STRING, (), "", "hand name (scenes/hands/<hand>)"),
    Column("object_id", STRING, (), "", "object id in the job's object set"),
    Column("object_category", STRING, (), "", "object category (ball, mug, ...)"),
    Column("object_scale", "float32", (), "", "object size relative to its nominal size"),
    Column("grasp_type", "int16", (), "", "Feix grasp type id (1-33, dexfactory.taxonomy)"),
    # the grasp, object frame
    Column("root_pos", "float32", (3,), "m", "hand root position in the object frame"),
    Column("root_quat", "float32", (4,), "", "hand root orientation in the object frame, wxyz"),
    Column("pregrasp_q", "float32", ("dof",), "rad", "joint targets before closing (fingers clear of the object)"),
    Column("grasp_q", "float32", ("dof",), "rad", "refined joint angles at the grasp"),
    Column("squeeze_q", "float32", ("dof",), "rad", "joint targets that press with the QP contact forces"),
    # validation (six-direction disturbance test)
    Column("success", "bool", (), "", "held in all six pushes under nominal physics"),
    Column("soft_success", "float32", (), "", "fraction of the K randomised replicas held, in [0, 1]"),
    Column("disp", "float32", (6,), "m", "max object translation per push direction (+x,-x,+y,-y,+z,-z), nominal; 1e3 = lost"),
    Column("rot_deg", "float32", (6,), "deg", "max object rotation per push direction, nominal; 1e3 = lost"),
    # analytic metrics
    Column("q1", "float32", (), "", "Ferrari-Canny Q1 of the measured contacts (scale-free)"),
    Column("n_contacts", "int16", (), "", "hand bodies within the contact distance of the object"),
    Column("finger_contacts", "uint8", (), "", "bitmask over the hand's contact groups that touch"),
    Column("max_penetration", "float32", (), "m", "deepest hand-object penetration at the grasp"),
    Column("qp_residual", "float32", (), "",
           "contact-force QP residual in [0, 1] (0 = the contacts cancel each of the six unit pushes)"),
    # tactile at the squeeze pose
    Column("tactile_depth", "float32", ("S", "H", "W"), "m", "object depth pressed into each fingertip pad"),
    Column("tactile_contact", "bool", ("S", "H", "W"), "", "pad cells in contact (depth above the threshold)"),
    # provenance
    Column("seed", "int64", (), "", "job seed"),
    Column("template_id", STRING, (), "", "template the grasp was refined from (synth.templates.template_id)"),
    Column("generation", "int32", (), "", "template generation (0 = shipped, n = grown in round n-1)"),
    Column("code_version", STRING, (), "", "dexfactory version that wrote the row"),
    # measured contacts and pregrasp clearance (template growth reads them)
    Column("contact_body", STRING, ("C",), "", "hand body of each measured contact; '' = padding", required=False),
    Column("contact_pos", "float64", ("C", 3), "m", "hand-side contact point, hand root frame; 0 = padding",
           required=False),
    Column("contact_normal", "float64", ("C", 3), "",
           "unit contact normal from the hand into the object, hand root frame; 0 = padding", required=False),
    Column("pregrasp_clearance", "float64", (), "m", "least finger-object distance at the pregrasp", required=False),
    Column("replica_success", "bool", ("K",), "", "held in all six pushes, per randomised replica", required=False),
)
COLUMNS: dict[str, Column] = {c.name: c for c in RECORD}
REQUIRED: tuple[str, ...] = tuple(c.name for c in RECORD if c.required)

# The randomised physics of each validation replica, under this HDF5 group: one dataset per
# randomised parameter of the preset (``randomize``), each (N, K, ...) in the parameter's units.
PARAMS_GROUP = "params"


def check_record(columns: Mapping[str, np.ndarray], params: Mapping[str, np.ndarray] | None = None, *,
                 where: str = "grasp batch") -> int:
    """Check a batch of rows against :data:`RECORD`.

    Args:
      columns: column name -> array over rows.
      params: ``params/`` name -> array over rows (per replica).
      where: what the batch is, for the error message.

    Returns:
      The row count.

    Raises:
      DataError: a required column is missing, a column is not declared, a column has the
        wrong number of axes, or the row counts differ.
    """
    unknown = sorted(set(columns) - set(COLUMNS))
    if unknown:
        raise DataError(f"{where}: columns {unknown} are not in the grasp record; declare them in "
                        "dexfactory/data/record.py (RECORD) before writing them")
    missing = [c for c in REQUIRED if c not in columns]
    if missing:
        raise DataError(f"{where} lacks record columns {missing}; every column of DESIGN.md's grasp record is required")
    lengths = {name: len(np.asarray(col)) for name, col in columns.items()}
    lengths.update({f"{PARAMS_GROUP}/{k}": len(np.asarray(v)) for k, v in (params or {}).items()})
    if len(set(lengths.values())) > 1:
        raise DataError(f"{where}: columns have different row counts: {lengths}")
    for name in columns:
        col, arr = COLUMNS[name], np.asarray(columns[name])
        if arr.ndim != col.rank + 1:
            raise DataError(f"grasp column '{name}' must have {col.rank + 1} dims (rows, {', '.join(map(str, col.shape))}),"
                            f" got shape {arr.shape}")
    return next(iter(lengths.values())) if lengths else 0


def cast_column(name: str, values) -> np.ndarray:
    """``values`` as the stored dtype of column ``name``.

    Args:
      name: a declared column.
      values: an array over rows.

    Returns:
      The array in the column's dtype (strings as numpy ``str``).
    """
    dtype = COLUMNS[name].dtype
    arr = np.asarray(values)
    if dtype == STRING:
        return arr.astype(str)
    return arr.astype(dtype)


def build_record(n: int, **columns) -> dict[str, np.ndarray]:
    """Assemble ``n`` rows of the grasp record, each column cast to its declared dtype.

    Args:
      n: the row count; a scalar value is repeated over the rows.
      **columns: one keyword per column (every required one, optionally the others).

    Returns:
      ``{name: array}`` in :data:`RECORD` order, ready for ``ShardStore.append``.

    Raises:
      DataError: as :func:`check_record` (an undeclared or missing column, a wrong shape).
    """
    out = {}
    for col in RECORD:
        if col.name not in columns:
            continue
        value = columns[col.name]
        if np.ndim(value) == 0 and col.rank == 0:
            value = np.full(n, value, dtype=object if col.dtype == STRING else None)
        out[col.name] = cast_column(col.name, value)
    out.update({k: v for k, v in columns.items() if k not in COLUMNS})  # rejected below, with the others
    rows = check_record(out, where="grasp rows")
    if out and rows != n:
        raise DataError(f"grasp rows: columns have {rows} rows, expected {n}")
    return out


def schema_table() -> str:
    """:data:`RECORD` as a Markdown table for the docs.

    Returns:
      One row per column: name (``(opt.)`` if not required), dtype, shape, units, meaning.
    """
    lines = ["| column | dtype | shape | units | meaning |", "|---|---|---|---|---|"]
    for c in RECORD:
        shape = "(N" + ("".join(f", {s}" for s in c.shape) if c.shape else ",") + ")"
        lines.append(f"| `{c.name}`{'' if c.required else ' (opt.)'} | {c.dtype} | {shape} | {c.units or '-'} | {c.meaning} |")
    return "\n".join(lines)


@dataclass
class Grasps:
    """N grasps of one hand in the object frame: the poses of the record, as float arrays.

    What the validation, tactile and viewer stages take; :meth:`dexfactory.data.GraspTable.grasps`
    makes one straight from a shard's columns.
    """

    root_pos: np.ndarray  # (N, 3) hand root position in the object frame
    root_quat: np.ndarray  # (N, 4) wxyz
    pregrasp_q: np.ndarray  # (N, dof)
    grasp_q: np.ndarray  # (N, dof)
    squeeze_q: np.ndarray  # (N, dof)
    object_scale: np.ndarray = None  # (N,) x nominal size; defaults to 1

    FIELDS = ("root_pos", "root_quat", "pregrasp_q", "grasp_q", "squeeze_q", "object_scale")

    def __post_init__(self):
        self.root_pos = np.atleast_2d(np.asarray(self.root_pos, dtype=float))
        n = self.root_pos.shape[0]
        self.root_quat = np.atleast_2d(np.asarray(self.root_quat, dtype=float))
        for name in ("pregrasp_q", "grasp_q", "squeeze_q"):
            setattr(self, name, np.atleast_2d(np.asarray(getattr(self, name), dtype=float)))
        self.object_scale = np.ones(n) if self.object_scale is None else np.broadcast_to(np.asarray(self.object_scale, dtype=float), (n,)).copy()
        shapes = {k: getattr(self, k).shape[0] for k in self.FIELDS[1:]}
        bad = {k: v for k, v in shapes.items() if v != n}
        if bad:
            raise DexfactoryError(f"grasps: root_pos has {n} rows but {bad}; every field needs one row per grasp")

    def __len__(self) -> int:
        return self.root_pos.shape[0]

    def take(self, index) -> "Grasps":
        """Rows ``index`` (an index array or a boolean mask)."""
        return Grasps(*(getattr(self, k)[index] for k in self.FIELDS))

    @classmethod
    def from_columns(cls, columns: Mapping[str, np.ndarray], *, normalise_quat: bool = False) -> "Grasps":
        """The grasps of record columns (``root_pos``, ``root_quat``, the three joint vectors and
        ``object_scale`` if present).

        Args:
          columns: column name -> array over rows (a shard's columns, a ``GraspTable``).
          normalise_quat: divide ``root_quat`` by its norm (float32 storage rounds it).

        Returns:
          A :class:`Grasps` over the same rows.
        """
        quat = np.asarray(columns["root_quat"], dtype=float)
        if normalise_quat:
            quat = quat / np.linalg.norm(quat, axis=-1, keepdims=True)
        scale = columns["object_scale"] if "object_scale" in columns else None
        return cls(root_pos=columns["root_pos"], root_quat=quat, pregrasp_q=columns["pregrasp_q"],
                   grasp_q=columns["grasp_q"], squeeze_q=columns["squeeze_q"], object_scale=scale)
