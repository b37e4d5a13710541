"""The notebooks run top to bottom (nbclient), sharing the session's small synthesis run."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"


def _run(path: Path, work: Path) -> None:
    nb = nbformat.read(path, as_version=4)
    env = {"DEXFACTORY_NOTEBOOK_DIR": str(work), "MPLBACKEND": "Agg"}
    old = {k: os.environ.get(k) for k in env}
    os.environ.update(env)  # the kernel inherits this process's environment
    try:
        nbclient.NotebookClient(nb, timeout=900, kernel_name="python3", resources={"metadata": {"path": str(work)}}).execute()
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def test_notebooks_run_top_to_bottom(small_run):
    # In the session's run directory: notebook 1 finds its job complete instead of synthesising again,
    # notebooks 2 and 3 the runs, trials and hybrid tests/test_learn.py made.
    paths = sorted(NOTEBOOKS.glob("*.ipynb"))
    assert len(paths) >= 3
    for path in paths:
        _run(path, small_run)
    assert (small_run / "generator" / "summary.json").exists()
    assert (small_run / "hybrid-set" / "hybrid.json").exists() and (small_run / "transfer" / "gaps.png").exists()
    assert (small_run / "generator-hybrid" / "summary.json").exists()
