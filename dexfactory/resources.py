"""Locate the declarative trees (``scenes/``, ``randomization/``, ``real_finetune/``).

In a wheel they live inside the package as ``dexfactory/_data/<tree>``; in a source checkout
(editable install) they sit beside the package at the repository root. Users may always pass a
path to their own file instead of a name.
"""

from __future__ import annotations

from pathlib import Path

from dexfactory.errors import UnknownNameError

_PACKAGE_DIR = Path(__file__).resolve().parent
TREES = ("scenes", "randomization", "real_finetune")


def tree(name: str) -> Path:
    """Return the directory of one declarative tree, e.g. ``tree("scenes")``."""
    if name not in TREES:
        raise ValueError(f"unknown tree {name!r}; expected one of {TREES}")
    for candidate in (_PACKAGE_DIR / "_data" / name, _PACKAGE_DIR.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"dexfactory data tree {name!r} not found next to {_PACKAGE_DIR}")


def resolve(tree_name: str, name_or_path: str | Path, subdir: str = "", suffix: str = ".yaml") -> Path:
    """Find a named entry of a tree (``resolve("randomization", "default")``) or accept a path.

    A bare name (no directory part, no suffix) is looked up first as
    ``<tree>/<subdir>/<name><suffix>`` (or a directory of that name), so a file or folder of
    the same name in the working directory does not shadow a shipped entry (write ``./name``
    for that one); anything else that exists as a path on disk is returned as it is.
    """
    path = Path(name_or_path).expanduser()
    base = tree(tree_name) / subdir if subdir else tree(tree_name)
    bare = isinstance(name_or_path, str) and Path(name_or_path).name == name_or_path and not Path(name_or_path).suffix
    shipped = [base / f"{name_or_path}{suffix}", base / str(name_or_path)] if bare else []
    for candidate in shipped + [path]:
        if candidate.exists():
            return candidate.resolve() if candidate is path else candidate
    for candidate in (base / f"{name_or_path}{suffix}", base / str(name_or_path)):
        if candidate.exists():
            return candidate
    known = sorted(p.stem for p in base.iterdir()) if base.is_dir() else []
    raise UnknownNameError(
        f"{name_or_path!r} is neither a file nor a known entry of {base}; "
        f"known: {', '.join(known) or 'none'}. Pass one of these names or a path to your own file."
    )
