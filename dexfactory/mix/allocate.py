"""Real-collection budget: demos per (type, category) ∝ gap × uncertainty, with floors and caps,
written as session plans the real module runs as they are.

Each cell with trials gets the floor; the rest of the budget goes to cells whose gap is
measured (not flagged) and above ``min_gap``, in proportion to ``gap × width of the real-success
interval`` (a wide interval is worth more demos), none above the cap (water-filling: what a
capped cell cannot take is shared among the others), rounded by largest remainders so the
counts add up. A cell whose gap could not be measured gets the floor only: no gap is guessed.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import yaml

from dexfactory.errors import ConfigError
from dexfactory.mix.config import AllocationConfig
from dexfactory.mix.gaps import ALL, GapRow


@dataclass
class Cell:
    hand: str
    grasp_type: int
    grasp_name: str
    category: str
    gap: float | None
    uncertainty: float
    score: float
    demos: int
    hours: float
    reason: str


def _cells(rows: list[GapRow], by: str) -> list[GapRow]:
    if by == "type":
        return [r for r in rows if r.category == ALL]
    return [r for r in rows if r.category != ALL]


def proportional(scores: np.ndarray, total: int, caps: np.ndarray) -> np.ndarray:
    """Integers summing to ``min(total, caps.sum())`` (over positive scores), ∝ scores, each <= its cap.

    Args:
      scores: (n,) non-negative weights.
      total: units to hand out.
      caps: (n,) most units per entry.

    Returns:
      (n,) int allocation.
    """
    scores = np.asarray(scores, float)
    caps = np.asarray(caps, float)
    alloc = np.zeros(len(scores))
    free = scores > 0
    left = float(min(total, caps[free].sum()))
    while left > 1e-9 and free.any():
        share = left * scores * free / scores[free].sum()
        over = free & (alloc + share >= caps)
        if not over.any():
            alloc += share
            break
        left -= float((caps[over] - alloc[over]).sum())
        alloc[over] = caps[over]
        free &= ~over
    whole = np.floor(alloc + 1e-9)
    short = int(round(min(total, caps[scores > 0].sum()) - whole.sum()))
    order = np.argsort(-(alloc - whole))
    for i in order[:max(short, 0)]:
        if whole[i] < caps[i]:
            whole[i] += 1
    return whole.astype(int)


def allocate(rows: list[GapRow], config: AllocationConfig) -> list[Cell]:
    """Demos per cell for ``config.budget`` (see the module docstring).

    Args:
      rows: gap rows (``compute_gaps``).
      config: budget, throughput, floor, cap, ``min_gap`` and the cell granularity.

    Returns:
      One :class:`Cell` per (hand, type[, category]) with trials, highest allocation first.
    """
    cells = _cells(rows, config.by)
    if not cells:
        return []
    n_floor = config.floor * len(cells)
    if n_floor > config.budget:
        raise ConfigError(f"allocation: floor {config.floor} x {len(cells)} cells = {n_floor} demos is above the "
                          f"budget {config.budget}; lower 'floor' or raise 'budget'")
    measured = np.array([r.flag == "ok" and r.gap is not None and r.gap > config.min_gap for r in cells])
    gap = np.array([max(r.gap, 0.0) if r.gap is not None else 0.0 for r in cells])
    unc = np.array([r.uncertainty for r in cells])
    score = np.where(measured, gap * unc, 0.0)
    extra = proportional(score, config.budget - n_floor, np.full(len(cells), config.cap - config.floor))
    out = []
    for r, s, e, m in zip(cells, score, extra, measured):
        demos = config.floor + int(e)
        why = ("gap x uncertainty" if m else "too few trials: floor only" if r.flag != "ok"
               else f"gap <= {config.min_gap:g}: floor only")
        out.append(Cell(r.hand, r.grasp_type, r.grasp_name, r.category, r.gap, float(r.uncertainty), float(s),
                        demos, demos / config.demos_per_hour, why))
    return sorted(out, key=lambda c: (-c.demos, c.grasp_type, c.category))


def write_sessions(cells: list[Cell], out: str | Path, config: AllocationConfig, *, object_set: str = "household",
                   operators: tuple[str, ...] = ("op_a", "op_b")) -> list[Path]:
    """Session templates (``real_finetune/sessions/`` YAML) and the exact plans (``dexfactory real collect --plan``).

    Cells are grouped into sessions of at most five types (the real module's 3-5 per session;
    fewer than three are padded with the next types of the allocation at 0 demos). Each plan's
    production demos follow the allocation exactly, interleaved over its cells, on objects of
    the allocated categories.

    Args:
      cells: the allocation.
      out: directory for ``session-NN.yaml`` and ``session-NN.plan.json``.
      config: throughput and the template the sessions start from.
      object_set: where objects of each category are taken from.
      operators: operator rotation of the sessions.

    Returns:
      Paths of the plan JSON files.
    """
    from dexfactory.real.profiles import load_session_template  # noqa: PLC0415
    from dexfactory.real.sessions import DemoSpec, SessionPlan, make_plan  # noqa: PLC0415
    from dexfactory.scene.objects import load_object_set  # noqa: PLC0415

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    base = load_session_template(config.session_template)
    catalogue = load_object_set(object_set)
    by_cat: dict[str, list] = {}
    for o in catalogue:
        by_cat.setdefault(o.category, []).append(o)
    todo = [c for c in cells if c.demos > 0]
    hands = sorted({c.hand for c in todo})
    paths = []
    k = 0
    for hand in hands:
        mine = [c for c in todo if c.hand == hand]
        types = list(dict.fromkeys(c.grasp_type for c in mine))
        others = list(dict.fromkeys(c.grasp_type for c in cells if c.hand == hand and c.grasp_type not in types))
        for s in range(0, len(types), 5):
            group = types[s:s + 5]
            listed = group + [t for t in others + types if t not in group][: max(0, 3 - len(group))]
            if len(listed) < 3:
                from dexfactory.taxonomy import GRASP_TYPES  # noqa: PLC0415

                listed += [g.id for g in GRASP_TYPES if g.id not in listed][: 3 - len(listed)]
            sc = [c for c in mine if c.grasp_type in group]
            cats = list(dict.fromkeys(c.category for c in sc if c.category != ALL))
            objs = [o for cat in cats for o in by_cat.get(cat, [])]
            objs += [o for o in catalogue if o not in objs]
            objs = objs[: max(5, min(10, len([o for cat in cats for o in by_cat.get(cat, [])])))]
            total = sum(c.demos for c in sc)
            blocks = max(1, math.ceil(total / (config.demos_per_hour * base.block_minutes / 60.0)))
            block_minutes = 60.0 * total / (blocks * config.demos_per_hour)
            tpl = base.model_copy(update={
                "name": f"mix-session-{k:02d}", "hand": hand, "grasp_types": tuple(listed),
                "objects": tuple(o.id for o in objs), "object_set": object_set, "n_objects": len(objs),
                "demos_per_hour": config.demos_per_hour, "blocks": blocks, "block_minutes": block_minutes,
                "operators": tuple(operators)})
            plan = make_plan(tpl, n_demos=total)
            queue = _interleave(sc, by_cat, objs)
            demos, q = [], 0
            # every session's plan numbers from ep-00001: prefixed, one allocation's sessions can be
            # mixed (`dexfactory mix` refuses clashing episode ids across --real directories)
            prefix = f"s{k:02d}-"
            for d in plan.demos:
                if d.practice:
                    demos.append(DemoSpec(prefix + d.episode_id, d.grasp_type, d.grasp_name, d.object_id,
                                          d.object_category, d.operator_id, d.block, True))
                    continue
                c, obj = queue[q]
                q += 1
                demos.append(DemoSpec(prefix + d.episode_id, c.grasp_type, c.grasp_name, obj.id, obj.category,
                                      d.operator_id, d.block, False))
            plan = SessionPlan(plan.name, plan.hand, plan.grasp_types, plan.objects, plan.demos_per_hour,
                               plan.blocks, demos, plan.split_targets)
            yml = out / f"session-{k:02d}.yaml"
            _atomic(yml, "# generated by `dexfactory allocate`: grasp types and objects where sim transfers worst.\n"
                         f"# `dexfactory real collect --plan session-{k:02d}.plan.json` runs the allocation exactly; `real plan\n"
                         "# --template` on this file spreads the demos evenly over its types (padded to a session's 3).\n"
                         + yaml.safe_dump(json.loads(tpl.model_dump_json()), sort_keys=False))
            paths.append(plan.save(out / f"session-{k:02d}.plan.json"))
            k += 1
    _atomic(out / "allocation.json", json.dumps({"config": config.model_dump(), "cells": [asdict(c) for c in cells]},
                                                 indent=1))
    return paths


def _interleave(cells: list[Cell], by_cat: dict, objs: list) -> list:
    """(cell, object) per demo, round-robin over cells while each has demos left, cycling its objects."""
    left = {id(c): c.demos for c in cells}
    turn = {id(c): 0 for c in cells}
    queue = []
    while any(left.values()):
        for c in cells:
            if left[id(c)] <= 0:
                continue
            pool = [o for o in by_cat.get(c.category, []) if o in objs] or objs
            queue.append((c, pool[turn[id(c)] % len(pool)]))
            turn[id(c)] += 1
            left[id(c)] -= 1
    return queue


def _atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".partial")
    tmp.write_text(text)
    os.replace(tmp, path)
