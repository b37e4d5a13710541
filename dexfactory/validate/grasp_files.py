"""Read grasps to validate: a YAML grasp list (``scenes/grasps/examples.yaml`` format), or the
stored grasps of a synthesis job (its directory, or one of its shards).

Each YAML entry: ``hand``, ``object`` (id in an object set), ``object_scale``, ``root_pos`` (3),
``root_quat`` (4, wxyz), ``pregrasp_q``/``grasp_q``/``squeeze_q`` (dof, hand.yaml order),
optional ``expected_success`` and ``note``. Stored grasps become the same entries with the
stored nominal label as ``expected_success``: re-validating them on a fresh scene (another
engine, another machine) checks the job's labels. Grasps are grouped by (hand, object set,
object) because one scene serves each group.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pydantic

from dexfactory.data import load_manifest, open_grasps
from dexfactory.errors import ConfigError, DataError
from dexfactory.resources import tree
from dexfactory.scene.hands import MENAGERIE_PREFIX, load_job_hand
from dexfactory.taxonomy import grasp_type as feix
from dexfactory.data.record import Grasps
from dexfactory.yamlconfig import format_validation_error, read_yaml

EXAMPLES = "examples"


class GraspEntry(pydantic.BaseModel):
    """One grasp of a YAML grasp list (the only per-row grasp type: it parses user files)."""

    model_config = pydantic.ConfigDict(extra="forbid")
    hand: str
    object: str
    object_set: str = "household"
    object_scale: float = pydantic.Field(default=1.0, gt=0)
    root_pos: tuple[float, float, float]
    root_quat: tuple[float, float, float, float]
    pregrasp_q: list[float]
    grasp_q: list[float]
    squeeze_q: list[float]
    expected_success: bool | None = None
    grasp_type: int | None = pydantic.Field(None, ge=1, le=33, description="Feix id, if known (stored grasps carry theirs)")
    note: str = ""


class GraspFile(pydantic.BaseModel):
    model_config = pydantic.ConfigDict(extra="forbid")
    grasps: list[GraspEntry] = pydantic.Field(min_length=1)


@dataclass
class GraspGroup:
    """The grasps on one (hand, object set, object) — one scene — and their per-row labels.

    ``expected_success`` / ``grasp_type`` hold None where a YAML entry gives none; ``note`` is
    the entry's note (a stored grasp's: its type name).
    """

    hand: str
    object_set: str
    object: str
    grasps: Grasps
    expected_success: list  # (N,) bool | None
    grasp_type: list  # (N,) int | None
    note: list  # (N,) str

    def __len__(self) -> int:
        return len(self.grasps)


def resolve_grasp_file(name_or_path: str | Path) -> Path:
    """A path, or ``examples`` for the bundled ``scenes/grasps/examples.yaml``.

    Args:
      name_or_path: ``"examples"`` or a path.

    Returns:
      The file's path.
    """
    if str(name_or_path) == EXAMPLES:
        return tree("scenes") / "grasps" / "examples.yaml"
    path = Path(name_or_path)
    if not path.exists():
        raise ConfigError(f"{path}: grasp file not found; pass a YAML grasp list, a synthesis job directory "
                          "(or one of its grasps-*.h5 shards), or 'examples'")
    return path


def is_stored_grasps(path: Path) -> bool:
    """A synthesis job directory or a shard file (else: a YAML grasp list).

    Args:
      path: a path.

    Returns:
      True for a job directory or an ``.h5`` shard.
    """
    return path.is_dir() or path.suffix == ".h5"


def load_stored_grasps(path: str | Path, *, sample: int | None = None, seed: int = 0,
                       grasp_type=None) -> list[GraspGroup]:
    """Grasps of a synthesis job (``path``: its directory, or a shard inside it) as validation
    groups whose ``expected_success`` is the stored nominal label.

    ``sample`` draws that many rows at random (``seed``), stratified by grasp type so rare types
    are checked too; ``grasp_type`` filters first (Feix id, name, or a list of them).

    Args:
      path: a job directory or a shard file.
      sample: how many rows to draw (None: all).
      seed: seed of the draw.
      grasp_type: a Feix id, name, or a list of them (None: all types).

    Returns:
      One ``GraspGroup`` per (hand, object set, object).
    """
    path = Path(path)
    job_dir = path if path.is_dir() else path.parent
    try:
        manifest = load_manifest(job_dir)
        objects = manifest["config"]["objects"]
    except (DataError, KeyError) as exc:
        raise ConfigError(f"{path}: re-validating stored grasps needs the job's manifest.json (it names the object set) "
                          f"in {job_dir}; pass the job directory or a shard inside it ({exc})") from exc
    # Jobs record where their hand and object set are (synth.context.job_inputs): read them from
    # there, not by name from the working directory; older manifests name them only.
    inputs = (manifest.get("state") or {}).get("inputs") or {}
    hand_ref = None
    if inputs.get("hand"):
        load_job_hand(inputs["hand"], str(job_dir / "manifest.json"))
        hand_ref = inputs["hand"]["path"]
    objects = inputs.get("objects", objects)
    table = open_grasps(path, grasp_type=grasp_type)
    if len(table) == 0:
        raise ConfigError(f"{path}: no stored grasps" + (f" of type {grasp_type}" if grasp_type is not None else ""))
    table = table.select(_stratified_sample(table["grasp_type"], sample, seed))
    grasps = table.grasps()
    keys = list(zip(table["hand"].tolist(), table["object_id"].tolist()))
    groups = []
    for hand, obj in dict.fromkeys(keys):  # first-seen order, as the rows come
        rows = np.flatnonzero([k == (hand, obj) for k in keys])
        types = table["grasp_type"][rows].astype(int).tolist()
        groups.append(GraspGroup(hand_ref or str(hand), str(objects), str(obj), grasps.take(rows),
                                 expected_success=table["success"][rows].astype(bool).tolist(), grasp_type=types,
                                 note=[feix(t).name for t in types]))
    return groups


def _stratified_sample(types: np.ndarray, sample: int | None, seed: int) -> np.ndarray:
    """``sample`` row indices spread evenly over the grasp types present (all rows if None)."""
    if sample is None or sample >= len(types):
        return np.arange(len(types))
    rng = np.random.default_rng(seed)
    by_type = {t: rng.permutation(np.flatnonzero(types == t)) for t in np.unique(types)}
    order = rng.permutation(sorted(by_type))  # a sample smaller than the type count favours no ids
    picked: list[int] = []
    depth = 0
    while len(picked) < sample:  # round-robin over types, so each type gets its share
        for t in order:
            if depth < len(by_type[t]) and len(picked) < sample:
                picked.append(int(by_type[t][depth]))
        depth += 1
    return np.sort(np.array(picked))


def _grouped(entries: list[GraspEntry]) -> list[GraspGroup]:
    groups: dict[tuple[str, str, str], list[GraspEntry]] = {}
    for e in entries:
        groups.setdefault((e.hand, e.object_set, e.object), []).append(e)
    out = []
    for (hand, oset, obj), members in groups.items():
        g = Grasps(*(np.array([getattr(e, name) for e in members], dtype=float) for name in Grasps.FIELDS))
        out.append(GraspGroup(hand, oset, obj, g, expected_success=[e.expected_success for e in members],
                              grasp_type=[e.grasp_type for e in members], note=[e.note for e in members]))
    return out


def load_grasp_file(path: str | Path) -> list[GraspGroup]:
    """Parse and validate a YAML grasp list; one group per (hand, object set, object).

    Args:
      path: the YAML file.

    Returns:
      The ``GraspGroup`` list.

    Raises:
      ConfigError: invalid YAML (file and field named).
    """
    path = Path(path)
    try:
        parsed = GraspFile.model_validate(read_yaml(path))
    except pydantic.ValidationError as exc:
        raise ConfigError(format_validation_error(str(path), exc)) from exc
    for i, e in enumerate(parsed.grasps):
        n = {len(e.pregrasp_q), len(e.grasp_q), len(e.squeeze_q)}
        if len(n) != 1:
            raise ConfigError(f"{path}: grasps[{i}]: pregrasp_q, grasp_q and squeeze_q must have the same length (the hand's dof)")
        if abs(np.linalg.norm(e.root_quat) - 1.0) > 1e-3:
            raise ConfigError(f"{path}: grasps[{i}].root_quat is not a unit quaternion (wxyz); normalise it")
    # a relative hand or object-set path is the file's neighbour, not the working directory's
    entries = [e.model_copy(update={"hand": _beside(path, e.hand), "object_set": _beside(path, e.object_set)})
               for e in parsed.grasps]
    return _grouped(entries)


def _beside(path: Path, ref: str) -> str:
    """``ref`` (a name or a path in the grasp file ``path``) with a relative path taken from the file's directory."""
    as_path = Path(ref).expanduser()
    bare = as_path.name == ref and not as_path.suffix   # a shipped name ("allegro", "household")
    if bare or ref.startswith(MENAGERIE_PREFIX):
        return ref
    return str(as_path if as_path.is_absolute() else (path.parent / as_path).resolve())
