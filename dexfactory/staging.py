"""Write an output directory all at once: a staging directory renamed to the target when complete.

Exporters (``dexfactory export ...``) and object-set writers (``dexfactory objects ...``) use it, so
their ``--out`` is either absent, untouched, or complete, never half-written.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

from dexfactory.errors import DataError


@contextlib.contextmanager
def staged_output(out: str | Path, *, overwrite: bool = False) -> Iterator[Path]:
    """Yield a staging directory beside ``out``; rename it to ``out`` only if the block succeeds.

    A failure (an exception, Ctrl-C) removes the staging directory, so ``out`` is either absent,
    untouched, or the complete export.

    Args:
        out: the export directory to create.
        overwrite: replace an existing ``out`` (only after the new export is complete).

    Raises:
        DataError: ``out`` exists and ``overwrite`` is False.
    """
    out = Path(out)
    if out.exists() and not overwrite:
        raise DataError(f"{out}: already exists; choose another --out or pass --overwrite")
    out.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    try:
        yield stage
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    if out.exists():
        old = out.with_name(f".{out.name}.old-{os.getpid()}")
        os.replace(out, old)
        os.replace(stage, out)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(stage, out)
