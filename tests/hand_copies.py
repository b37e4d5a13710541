"""Editable copies of a shipped hand for the tests that break one on purpose."""

from __future__ import annotations

import shutil
from pathlib import Path

from dexfactory.resources import tree


def copy_hand(tmp_path: Path, name: str = "shadow") -> Path:
    """The shipped hand ``name`` (MJCF + hand.yaml) copied to ``tmp_path / name``."""
    dst = tmp_path / name
    shutil.copytree(tree("scenes") / "hands" / name, dst)
    return dst


def edit(path: Path, old: str, new: str) -> None:
    """Replace the first ``old`` in ``path`` with ``new``; ``old`` must be there."""
    text = path.read_text()
    assert old in text, f"test setup: {old!r} not in {path}"
    path.write_text(text.replace(old, new, 1))


def gripper(tmp_path: Path, keep: dict[str, str], name: str = "gripper") -> Path:
    """A smaller hand cut from the Allegro: only the fingers in ``keep`` (Allegro finger -> the
    name the gripper's hand.yaml gives it), their bodies, joints and actuators; the rest of the
    MJCF removed. ``{"index": "f1", "thumb": "thumb"}`` is a two-finger gripper.

    Returns:
      The gripper's directory (``right_hand.xml`` + ``hand.yaml``).
    """
    import mujoco
    import yaml

    src = tree("scenes") / "hands" / "allegro"
    cfg = yaml.safe_load((src / "hand.yaml").read_text())
    spec = mujoco.MjSpec.from_file(str(src / "right_hand.xml"))
    gone = [f for f in cfg["fingers"] if f not in keep]
    gone_joints = {j for f in gone for j in cfg["fingers"][f]["joints"]}
    for act in [a for a in spec.actuators if a.target in gone_joints]:
        spec.delete(act)
    for f in gone:
        spec.delete(spec.body(cfg["fingers"][f]["contact_bodies"][0]))
    dst = tmp_path / name
    dst.mkdir()
    (dst / "right_hand.xml").write_text(spec.to_xml())
    kept = [i for i, j in enumerate(cfg["joints"]) if j["name"] not in gone_joints]
    cfg["name"] = name
    cfg["joints"] = [cfg["joints"][i] for i in kept]
    cfg["normalization"] = {k: [v[i] for i in kept] for k, v in cfg["normalization"].items()}
    cfg["fingers"] = {keep[f]: c for f, c in cfg["fingers"].items() if f in keep}
    cfg["tactile_sensors"] = [dict(p, finger=keep[p["finger"]]) for p in cfg["tactile_sensors"] if p["finger"] in keep]
    (dst / "hand.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return dst
