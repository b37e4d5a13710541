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
