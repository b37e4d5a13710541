"""A tiny grasp job on disk, made from the bundled example grasps (real validated grasps, every
record column), so dataset tests need no synthesis run."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def write_example_job(out: Path, hand: str = "allegro", grasp_types=(3, 11, 14), config: dict | None = None,
                      grasp_file: str | Path = "examples") -> Path:
    """Write the examples of ``hand`` as a one-shard job under ``out``; grasp types cycle through
    ``grasp_types`` so that splits and datasheets see several strata; ``config`` adds fields to
    the job's config (another config hash); ``grasp_file`` is the YAML grasp list to take them
    from (default the bundled examples; ``tests/shadow_grasps.yaml`` holds Shadow's)."""
    from dexfactory.data.shards import ShardStore
    from dexfactory.scene.objects import get_object
    from dexfactory.validate.grasp_files import load_grasp_file, resolve_grasp_file

    groups = [g for g in load_grasp_file(resolve_grasp_file(grasp_file)) if g.hand == hand]
    cols: dict[str, list] = {}
    for g in groups:
        obj = get_object(g.object)
        gr = g.grasps
        for i in range(len(gr)):
            row = {
                "hand": hand, "object_id": obj.id, "object_category": obj.category,
                "object_scale": float(gr.object_scale[i]), "root_pos": gr.root_pos[i], "root_quat": gr.root_quat[i],
                "pregrasp_q": gr.pregrasp_q[i], "grasp_q": gr.grasp_q[i], "squeeze_q": gr.squeeze_q[i],
                "success": True, "soft_success": 1.0, "disp": np.zeros(6), "rot_deg": np.zeros(6), "q1": 0.05,
                "n_contacts": 4, "finger_contacts": 15, "max_penetration": 0.0, "qp_residual": 0.0,
                "tactile_depth": np.zeros((3, 4, 4)), "tactile_contact": np.zeros((3, 4, 4), bool),
                "seed": 0, "template_id": "example", "generation": 0, "code_version": "test",
            }
            for k, v in row.items():
                cols.setdefault(k, []).append(v)
    n = len(cols["hand"])
    cols["grasp_type"] = [grasp_types[i % len(grasp_types)] for i in range(n)]
    store = ShardStore.open(out, {"example_job": hand, "objects": "household", "hand": hand, **(config or {})})
    store.append({k: np.asarray(v) for k, v in cols.items()}, round=0, chunk=0)
    store.update_state(complete=True)
    return out
