"""Read grasps to validate from a YAML grasp list (``scenes/grasps/examples.yaml`` format).

Each entry: ``hand``, ``object`` (id in an object set), ``object_scale``, ``root_pos`` (3),
``root_quat`` (4, wxyz), ``pregrasp_q``/``grasp_q``/``squeeze_q`` (dof, hand.yaml order),
optional ``expected_success`` and ``note``. Grasps are grouped by (hand, object) because one
scene serves each group.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pydantic

from dexfactory.errors import ConfigError
from dexfactory.resources import tree
from dexfactory.validate.disturbance import Grasps
from dexfactory.yamlconfig import format_validation_error, read_yaml

EXAMPLES = "examples"


class GraspEntry(pydantic.BaseModel):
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
    note: str = ""


class GraspFile(pydantic.BaseModel):
    model_config = pydantic.ConfigDict(extra="forbid")
    grasps: list[GraspEntry] = pydantic.Field(min_length=1)


@dataclass
class GraspGroup:
    hand: str
    object_set: str
    object: str
    grasps: Grasps
    entries: list[GraspEntry]


def resolve_grasp_file(name_or_path: str | Path) -> Path:
    """A path, or ``examples`` for the bundled ``scenes/grasps/examples.yaml``."""
    if str(name_or_path) == EXAMPLES:
        return tree("scenes") / "grasps" / "examples.yaml"
    path = Path(name_or_path)
    if not path.exists():
        raise ConfigError(f"{path}: grasp file not found; pass a YAML grasp list, a shard directory, or 'examples'")
    return path


def load_grasp_file(path: str | Path) -> list[GraspGroup]:
    """Parse and validate a YAML grasp list; one group per (hand, object set, object)."""
    path = Path(path)
    try:
        parsed = GraspFile.model_validate(read_yaml(path))
    except pydantic.ValidationError as exc:
        raise ConfigError(format_validation_error(str(path), exc)) from exc
    groups: dict[tuple[str, str, str], list[GraspEntry]] = {}
    for i, e in enumerate(parsed.grasps):
        n = {len(e.pregrasp_q), len(e.grasp_q), len(e.squeeze_q)}
        if len(n) != 1:
            raise ConfigError(f"{path}: grasps[{i}]: pregrasp_q, grasp_q and squeeze_q must have the same length (the hand's dof)")
        if abs(np.linalg.norm(e.root_quat) - 1.0) > 1e-3:
            raise ConfigError(f"{path}: grasps[{i}].root_quat is not a unit quaternion (wxyz); normalise it")
        groups.setdefault((e.hand, e.object_set, e.object), []).append(e)
    out = []
    for (hand, oset, obj), entries in groups.items():
        arr = lambda key: np.array([getattr(e, key) for e in entries], dtype=float)  # noqa: E731
        g = Grasps(arr("root_pos"), arr("root_quat"), arr("pregrasp_q"), arr("grasp_q"), arr("squeeze_q"), arr("object_scale"))
        out.append(GraspGroup(hand, oset, obj, g, entries))
    return out
