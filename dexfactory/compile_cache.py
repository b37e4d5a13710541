"""JAX's persistent compilation cache, on by default for every job (synthesis stage 1, MJX).

A module of its own because both the mjx engine and the synthesis pipeline turn it on, and the
cpu engine never imports the mjx one.
"""

from __future__ import annotations

import os
from pathlib import Path

import jax


def enable_compile_cache() -> str | None:
    """Point JAX's persistent compilation cache at ``~/.cache/dexfactory/jax`` unless the user
    chose one (``JAX_COMPILATION_CACHE_DIR``) or turned it off (``DEXFACTORY_JAX_CACHE=""``).

    On an H100 over half of a synthesis job's time after its first chunk was compiling (once per
    object and batch size); a second or resumed job on the machine loads those executables
    instead (on this CPU the tiny mjx job ran 212 s, then 181 s, with the same grasps). Stage 1
    of the CPU quick start compiles its optimiser once per object shape bucket (4 times, 10-17 s
    each on a 2-core CPU): a second job loads them.
    Returns the directory in use (None = off).
    """
    current = jax.config.jax_compilation_cache_dir
    if current:
        return current
    path = os.environ.get("DEXFACTORY_JAX_CACHE", str(Path.home() / ".cache" / "dexfactory" / "jax"))
    if not path:
        return None
    jax.config.update("jax_compilation_cache_dir", path)
    return path
