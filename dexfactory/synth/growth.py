"""Template growth: validated grasps of one round become templates of the next (Dexonomy).

A grown template keeps its parent's grasp type and required contact groups, takes the refined
joint angles and the *measured* contacts (hand-root-frame points on the hand colliders within
2 mm of the object, normals from the hand into the object), and carries ``generation`` =
parent + 1. Grasps whose template is already at ``max_generation`` do not grow further, and a
template identical to one the round already has (same ``template_id``) is not grown again.

Which grasps grow: per type, the successes on the (type, object) pairs that were hardest in
that round (lowest success rate among the stored candidates) first, one per object before a
second, ties broken by soft success then Q1 — so coverage of hard pairs is what grows.
"""

from __future__ import annotations

import numpy as np

from dexfactory.synth.templates import Contact, Template, template_id


def _contacts(bodies, points, normals) -> list[Contact]:
    """Template contacts, one per measured contact (empty body name = padding)."""
    out = []
    for b, p, n in zip(bodies, points, normals):
        if not b:
            continue
        n = np.asarray(n, dtype=float)
        n = n / max(np.linalg.norm(n), 1e-12)
        out.append(Contact(body=str(b), point=tuple(float(x) for x in p), normal=tuple(float(x) for x in n)))
    return out


def select_for_growth(rows: dict, max_per_type: int, parent_generation: np.ndarray, max_generation: int) -> np.ndarray:
    """Row indices of the successes that become templates (see module doc).

    Args:
      rows: a round's stored columns (``success``, ``grasp_type``, ``object_id``, ``soft_success``, ``q1``).
      max_per_type: the most grown templates per grasp type.
      parent_generation: (N,) generation of each row's template.
      max_generation: rows whose template is at this generation do not grow.

    Returns:
      Sorted row indices.
    """
    if not rows or max_per_type <= 0:
        return np.zeros(0, dtype=int)
    success = rows["success"].astype(bool)
    types = rows["grasp_type"].astype(int)
    objects = rows["object_id"].astype(str)
    rate = {}
    for t, o in set(zip(types.tolist(), objects.tolist())):
        sel = (types == t) & (objects == o)
        rate[(t, o)] = success[sel].mean()
    eligible = np.flatnonzero(success & (parent_generation < max_generation))
    chosen: list[int] = []
    for t in sorted(set(types[eligible].tolist())):
        idx = eligible[types[eligible] == t]
        key = sorted(idx.tolist(), key=lambda i: (rate[(t, objects[i])], -float(rows["soft_success"][i]),
                                                  -float(rows["q1"][i]), i))
        seen_objects: set[str] = set()
        first, second = [], []
        for i in key:
            (second if objects[i] in seen_objects else first).append(i)
            seen_objects.add(objects[i])
        chosen.extend((first + second)[:max_per_type])
    return np.array(sorted(chosen), dtype=int)


def grow(hand, templates: list, rows: dict, *, round_index: int, config) -> list:
    """New templates from one round's stored rows (``rows`` = shard columns of that round).

    Args:
      hand: the hand (its contact groups check the grown contacts).
      templates: the templates that round used (parents are found by ``template_id``).
      rows: the round's stored columns, the record's measured-contact columns included.
      round_index: the round the rows come from.
      config: a :class:`dexfactory.synth.config.GrowthConfig`.

    Returns:
      The new templates (generation = parent + 1).
    """
    if not rows or len(rows.get("grasp_type", ())) == 0:
        return []
    by_id = {template_id(t): t for t in templates}
    parents = [by_id.get(str(tid)) for tid in rows["template_id"]]
    gen = np.array([p.generation if p is not None else 1 << 30 for p in parents])
    chosen = select_for_growth(rows, config.per_type, gen, config.max_generation)
    grown = []
    known = set(by_id)
    for k, i in enumerate(chosen):
        parent = parents[i]
        contacts = _contacts(rows["contact_body"][i], rows["contact_pos"][i], rows["contact_normal"][i])
        touched = {c.body for c in contacts}
        groups = hand.contact_groups()
        if not contacts or any(not (set(groups[g]) & touched) for g in parent.required_groups):
            continue
        child = Template(
            hand=parent.hand, feix_id=parent.feix_id, name=parent.name,
            generation=int(parent.generation) + 1,
            q=[float(x) for x in rows["grasp_q"][i]],
            contacts=contacts,
            required_groups=list(parent.required_groups),
            source=f"grown in round {round_index} from {template_id(parent)} on {rows['object_id'][i]}",
        )
        # Two grasps that differ only by the object's symmetry (a box turned half a turn) grow
        # the same template; stage 1 seeds by template id, so a second copy would be aligned to
        # the very same candidates and store every grasp twice.
        if template_id(child) in known:
            continue
        known.add(template_id(child))
        grown.append(child)
    return grown
