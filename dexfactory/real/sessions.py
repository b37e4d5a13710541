"""Session plans, operator qualification and coverage tracking.

A session targets 3–5 grasp types on 5–10 objects: 5 min of warm-up (practice mode, not in
the dataset), 60 min production blocks at the target demos/hour separated by 10 min breaks,
operators rotated every 2 h. Coverage counts accepted demonstrations per
(grasp_type, object_category) against the 50/10/10 train/val/test targets.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

from dexfactory.errors import ConfigError, DataError
from dexfactory.real.profiles import SessionTemplate, SplitTargets


@dataclass(frozen=True)
class DemoSpec:
    episode_id: str
    grasp_type: int                 # Feix id
    grasp_name: str
    object_id: str
    object_category: str
    operator_id: str
    block: int
    practice: bool = False


@dataclass(frozen=True)
class Block:
    kind: str                       # "warmup" | "production" | "break"
    start_min: float
    end_min: float
    operator_id: str | None
    n_demos: int = 0


@dataclass
class SessionPlan:
    name: str
    hand: str
    grasp_types: list[tuple[int, str]]
    objects: list[tuple[str, str]]               # (id, category)
    demos_per_hour: float
    blocks: list[Block]
    demos: list[DemoSpec]
    split_targets: dict = field(default_factory=lambda: {"train": 50, "val": 10, "test": 10})

    @property
    def production_demos(self) -> list[DemoSpec]:
        return [d for d in self.demos if not d.practice]

    def to_json(self) -> dict:
        return {"name": self.name, "hand": self.hand, "grasp_types": self.grasp_types, "objects": self.objects,
                "demos_per_hour": self.demos_per_hour, "split_targets": self.split_targets,
                "blocks": [asdict(b) for b in self.blocks], "demos": [asdict(d) for d in self.demos]}

    @classmethod
    def from_json(cls, data: dict) -> "SessionPlan":
        return cls(data["name"], data["hand"], [tuple(g) for g in data["grasp_types"]],
                   [tuple(o) for o in data["objects"]], data["demos_per_hour"],
                   [Block(**b) for b in data["blocks"]], [DemoSpec(**d) for d in data["demos"]],
                   data.get("split_targets", {}))

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_json(), indent=1))
        return path

    @classmethod
    def load(cls, path: str | Path) -> "SessionPlan":
        try:
            return cls.from_json(json.loads(Path(path).read_text()))
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise DataError(f"{path}: not a session plan ({exc}); create one with `dexfactory real plan`") from exc


def make_plan(template: SessionTemplate, *, n_demos: int | None = None, warmup_demos: int = 1,
              existing: dict[tuple[int, str], int] | None = None) -> SessionPlan:
    """Generate a session plan from targets.

    ``n_demos`` overrides the production count implied by blocks × block length × demos/hour
    (a short rehearsal). Demos go to the (grasp_type, object) pairs in round-robin, the pairs
    whose (type, category) has the fewest accepted demos (``existing``) first.
    """
    from dexfactory.scene.objects import load_object_set  # noqa: PLC0415
    from dexfactory.taxonomy import grasp_type  # noqa: PLC0415

    where = f"session template {template.name!r}"
    if not 3 <= len(template.grasp_types) <= 5:
        raise ConfigError(f"{where}: field 'grasp_types' has {len(template.grasp_types)} entries; a session targets 3-5")
    types = [grasp_type(g) for g in template.grasp_types]
    catalogue = {o.id: o for o in load_object_set(template.object_set)}
    if template.objects:
        unknown = [o for o in template.objects if o not in catalogue]
        if unknown:
            raise ConfigError(f"{where}: field 'objects': {unknown} not in object set {template.object_set!r}")
        objects = [catalogue[o] for o in template.objects]
    else:
        objects = _diverse_objects(list(catalogue.values()), template.n_objects)
    if not 5 <= len(objects) <= 10:
        raise ConfigError(f"{where}: {len(objects)} objects; a session targets 5-10 (set 'objects' or 'n_objects')")
    if not template.operators:
        raise ConfigError(f"{where}: field 'operators' is empty; name at least one operator")

    per_block = max(1, int(round(template.demos_per_hour * template.block_minutes / 60.0)))
    total = n_demos if n_demos is not None else per_block * template.blocks
    blocks: list[Block] = []
    clock, operator_i, on_shift = 0.0, 0, 0.0
    remaining = total
    b = 0
    while remaining > 0:
        op = template.operators[operator_i % len(template.operators)]
        if on_shift == 0.0 and template.warmup_minutes > 0:
            blocks.append(Block("warmup", clock, clock + template.warmup_minutes, op, warmup_demos))
            clock += template.warmup_minutes
        n = min(per_block, remaining)
        minutes = template.block_minutes * n / per_block
        blocks.append(Block("production", clock, clock + minutes, op, n))
        clock += minutes
        on_shift += minutes / 60.0
        remaining -= n
        b += 1
        if remaining > 0:
            if on_shift + template.block_minutes / 60.0 > template.rotation_hours + 1e-9:
                operator_i += 1                 # rotate after 2 h: the next operator warms up afresh
                on_shift = 0.0
            blocks.append(Block("break", clock, clock + template.break_minutes, None))
            clock += template.break_minutes

    existing = dict(existing or {})
    pairs = [(t, o) for t in types for o in objects]
    demos: list[DemoSpec] = []
    count: dict[tuple[int, str], int] = {}
    k = 0
    for bi, block in enumerate(blocks):
        if block.kind == "break":
            continue
        for _ in range(block.n_demos):
            pairs.sort(key=lambda p: (existing.get((p[0].id, p[1].category), 0) + count.get((p[0].id, p[1].category), 0)))
            t, o = pairs[0]
            practice = block.kind == "warmup"
            if not practice:
                count[(t.id, o.category)] = count.get((t.id, o.category), 0) + 1
                pairs.append(pairs.pop(0))
            prefix = "practice" if practice else "ep"
            demos.append(DemoSpec(f"{prefix}-{k:05d}", t.id, t.name, o.id, o.category, block.operator_id, bi, practice))
            k += 1
    return SessionPlan(template.name, template.hand, [(t.id, t.name) for t in types],
                       [(o.id, o.category) for o in objects], template.demos_per_hour, blocks, demos,
                       template.split_targets.model_dump())


def _diverse_objects(objects, n: int):
    """First object of each category, then the rest, so a short list still spans categories."""
    seen, first, rest = set(), [], []
    for o in objects:
        (rest if o.category in seen else first).append(o)
        seen.add(o.category)
    return (first + rest)[:n]


# ------------------------------------------------------------------ operator qualification
@dataclass(frozen=True)
class Qualification:
    operator_id: str
    trials: int
    successes: int
    pass_rate: float

    @property
    def rate(self) -> float:
        return self.successes / self.trials if self.trials else 0.0

    @property
    def qualified(self) -> bool:
        return self.rate > self.pass_rate

    def to_json(self) -> dict:
        return {**asdict(self), "rate": self.rate, "qualified": self.qualified}


def qualify(operator_id: str, outcomes: list[bool], pass_rate: float = 0.85, n_objects: int = 10) -> Qualification:
    """Score the standardised test: one grasp on each of ``n_objects`` objects; qualified when > pass_rate."""
    if len(outcomes) != n_objects:
        raise DataError(f"qualification of {operator_id}: {len(outcomes)} trials, the test has {n_objects} objects")
    return Qualification(operator_id, len(outcomes), int(sum(bool(o) for o in outcomes)), pass_rate)


# ------------------------------------------------------------------ coverage
def split_of(episode_id: str, targets: SplitTargets | dict) -> str:
    """Deterministic train/val/test assignment in the target proportions (hash of the episode id)."""
    t = targets if isinstance(targets, dict) else targets.model_dump()
    total = t["train"] + t["val"] + t["test"]
    u = int(hashlib.sha1(episode_id.encode()).hexdigest()[:8], 16) / 0xFFFFFFFF * total
    return "train" if u < t["train"] else "val" if u < t["train"] + t["val"] else "test"


@dataclass
class CoverageCell:
    grasp_type: int
    grasp_name: str
    object_category: str
    recorded: int = 0
    accepted: int = 0
    train: int = 0
    val: int = 0
    test: int = 0

    def remaining(self, targets: dict) -> dict:
        return {s: max(0, targets[s] - getattr(self, s)) for s in ("train", "val", "test")}


def coverage(records: list[dict], targets: SplitTargets | dict = SplitTargets()) -> list[CoverageCell]:
    """Coverage per (grasp_type, object_category) from per-episode QA records (see :mod:`dexfactory.real.qa`)."""
    t = targets if isinstance(targets, dict) else targets.model_dump()
    cells: dict[tuple[int, str], CoverageCell] = {}
    for r in records:
        key = (int(r["grasp_type"]), r["object_category"])
        cell = cells.setdefault(key, CoverageCell(key[0], r.get("grasp_name", str(key[0])), key[1]))
        cell.recorded += 1
        if r["accepted"]:
            cell.accepted += 1
            split = split_of(r["episode_id"], t)
            setattr(cell, split, getattr(cell, split) + 1)
    return sorted(cells.values(), key=lambda c: (c.grasp_type, c.object_category))
