"""What every benchmark records about the machine it ran on (imported by the scripts beside it)."""

from __future__ import annotations

import json
import os
import platform
from pathlib import Path


def cpu_model() -> str:
    """The CPU's model name (Linux /proc/cpuinfo), else what ``platform`` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def cpu_cores() -> int:
    return os.cpu_count() or 1


def write_result(report: dict, out: Path, indent: int = 1) -> Path:
    """Write a benchmark's JSON result whole: a temp file renamed into place, so a run killed
    mid-write leaves the previous result, never half a file.

    Args:
      report: the JSON-serialisable result.
      out: the result path (its folder is created).
      indent: JSON indentation.

    Returns:
      ``out``.
    """
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(json.dumps(report, indent=indent))
    tmp.replace(out)
    return out
