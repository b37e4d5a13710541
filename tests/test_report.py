"""The synth report's coverage grid: every (type, category) cell of the job, the empty ones too."""

from __future__ import annotations

import json

import numpy as np

from dexfactory.data.shards import FORMAT, FORMAT_VERSION, MANIFEST, load_manifest
from dexfactory.synth.report import coverage, write_report

# object id -> category of a made-up object set: two mugs, a ball, a box nothing was run on
OBJECTS = {"mug_a": "mug", "mug_b": "mug", "ball_a": "ball", "box_a": "box"}


def _chunk(chunk, object_id, types, success, candidates) -> dict:
    """A manifest shard entry: rows of ``types`` on ``object_id`` (their ``success``), ``candidates`` per type."""
    types, success = np.array(types, int), np.array(success, bool)
    counts = [{"grasp_type": int(t), "object_category": OBJECTS[object_id], "rows": int(np.sum(types == t)),
               "success": int(np.sum(success[types == t]))} for t in np.unique(types)]
    per_type = {str(t): {"candidates": n, "refined": int(np.sum(types == t)), "success": int(np.sum(success[types == t])),
                         "soft_success_sum": 0.0} for t, n in candidates.items()}
    return {"file": None, "round": 0, "chunk": chunk, "rows": len(types), "success": int(success.sum()),
            "counts": counts, "stats": {"object_id": object_id, "per_type": per_type, "reasons": {}}}


def _job(tmp_path, record_state=True):
    """A job directory holding only a manifest of three chunks (no shard files)."""
    shards = [_chunk(0, "mug_a", [1, 1, 14], [True, False, True], {1: 5, 14: 2}),
              _chunk(1, "mug_b", [1], [True], {1: 3, 11: 4}),       # type 11 ran on a mug, none survived
              _chunk(2, "ball_a", [11, 11], [True, True], {11: 6})]
    total: dict = {}
    for s in shards:
        for c in s["counts"]:
            e = total.setdefault((c["grasp_type"], c["object_category"]), [0, 0])
            e[0] += c["rows"]
            e[1] += c["success"]
    manifest = {"format": FORMAT, "format_version": FORMAT_VERSION, "code_version": "test", "config_hash": "0" * 16,
                "config": {"hand": "shadow", "objects": "made_up", "n": 10}, "shards": shards, "complete": True,
                "total_rows": sum(s["rows"] for s in shards), "total_success": sum(s["success"] for s in shards),
                "counts": [{"grasp_type": t, "object_category": c, "rows": n, "success": k} for (t, c), (n, k) in sorted(total.items())],
                "state": {"objects": OBJECTS, "types": [1, 11, 14]} if record_state else {}}
    (tmp_path / MANIFEST).write_text(json.dumps(manifest))
    return tmp_path


def test_coverage_counts_every_cell_and_keeps_the_empty_ones(tmp_path):
    cov = coverage(load_manifest(_job(tmp_path)))
    assert cov["types"] == [1, 11, 14]
    assert cov["categories"] == ["ball", "box", "mug"]   # the box: in the set, never run on
    cells = cov["cells"]
    assert len(cells) == 9
    assert cells[(1, "mug")] == {"candidates": 8, "refined": 3, "success": 2}
    assert cells[(11, "mug")] == {"candidates": 4, "refined": 0, "success": 0}
    assert cells[(11, "ball")] == {"candidates": 6, "refined": 2, "success": 2}
    assert cells[(14, "mug")] == {"candidates": 2, "refined": 1, "success": 1}
    for t in (1, 11, 14):
        assert cells[(t, "box")] == {"candidates": 0, "refined": 0, "success": 0}
    assert cells[(1, "ball")]["candidates"] == cells[(14, "ball")]["candidates"] == 0


def test_report_shows_the_grid_with_empty_cells_and_a_heat_map(tmp_path):
    out = _job(tmp_path)
    text = write_report(out).read_text()
    assert "## Coverage per (type, category)" in text
    assert "| type | name | ball | box | mug | categories |" in text
    section = text.split("## Coverage per (type, category)")[1].split("\n## ")[0]
    rows = {line.split("|")[1].strip(): [c.strip() for c in line.split("|")[3:-1]]
            for line in section.splitlines() if line.startswith("| 1") and not line.startswith("| type")}
    assert rows["1"] == ["—", "—", "2/8", "1"]
    assert rows["11"] == ["2/6", "—", "0/4", "1"]
    assert rows["14"] == ["—", "—", "1/2", "1"]
    assert "6 of 9 cells have no validated grasp; 3 of 3 types validate on fewer than 3 categories." in text
    assert (out / "grasps_per_type_category.png").stat().st_size > 1000


def test_a_manifest_without_the_recorded_set_shows_the_cells_it_has(tmp_path):
    cov = coverage(load_manifest(_job(tmp_path, record_state=False)))
    assert cov["types"] == [1, 11, 14] and cov["categories"] == ["ball", "mug"]
    # the chunk with no rows of type 11 on a mug still has a mug row (type 1) naming its category
    assert cov["cells"][(11, "mug")]["candidates"] == 4
