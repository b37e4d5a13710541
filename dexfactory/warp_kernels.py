"""MJX-Warp's CUDA kernels built ahead of time, on any machine (no GPU needed): the build tool
behind ``dexfactory build-warp-kernels`` (and ``benchmarks/remote/pack.sh``), kept beside the CLI
because no stage imports it.

A fresh GPU machine spends its first synthesis chunk having Warp compile MJX-Warp's CUDA
kernels (minutes; docs/architecture.md gives the figures). Warp compiles a module for a given
architecture without a GPU (``wp.compile_aot_module``; NVRTC ships inside warp-lang) into the
kernel cache a GPU run loads from.

Which modules a job needs depends on the models, since MJX-Warp makes some kernels per model
(collision pairs, solver sizes). So each object's scenes are first run for a couple of steps on
Warp's CPU device, which defines those kernels; every module defined then is compiled.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import numpy as np

from dexfactory.errors import DexfactoryError


def build_warp_kernels(hand, objects, arch: int = 90, cache_dir: str | Path | None = None,
                       select: Callable[[str], bool] | None = None, on_module=None) -> list[Path]:
    """Compile the Warp modules a synthesis job on ``hand`` and ``objects`` uses for CUDA
    ``arch`` (90 = H100/H200) into ``cache_dir`` (None = Warp's kernel cache, where a GPU run
    on this machine looks). ``select`` keeps modules by name. Returns the compiled files."""
    from dexfactory.scene.assemble import assemble
    from dexfactory.sim import Phase, Schedule, State
    from dexfactory.sim.mjx import MjxBackend, warp_available

    if not warp_available():
        raise DexfactoryError("building Warp kernels needs warp-lang: pip install 'dexfactory[gpu]'")
    import warp as wp
    # Warp lists every module defined in the process only in this private registry.
    from warp._src.context import user_modules

    backend = MjxBackend(impl="warp")
    for obj in objects:
        # The free-object validation scene and the fixed-object refinement scene.
        for scene in (assemble(hand, obj), assemble(hand, obj, object_joint="fixed")):
            m = scene.model
            state = State.initial(m, np.tile(m.qpos0, (2, 1)), ctrl=np.zeros((2, m.nu)))
            backend.run(scene, Schedule((Phase("define", 2),)), state)
    previous = wp.config.kernel_cache_dir
    if cache_dir is not None:
        Path(cache_dir).mkdir(parents=True, exist_ok=True)
        wp.config.kernel_cache_dir = str(cache_dir)
    built: list[Path] = []
    try:
        for module in list(user_modules.values()):
            if select is not None and not select(module.name):
                continue
            try:
                built += wp.compile_aot_module(module, arch=arch, use_ptx=False)
            except RuntimeError as exc:
                if "No compilable kernels" not in str(exc):  # helper modules hold only functions
                    raise
                continue
            if on_module is not None:
                on_module(module.name)
    finally:
        wp.config.kernel_cache_dir = previous
    return built
