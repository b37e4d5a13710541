"""Tactile proxies: per-fingertip depth, contact, force and centroid, vectorised in JAX.

See ``docs/tactile.md`` for the model and the API.
"""

from dexfactory.tactile.config import DEFAULT_STIFFNESS, TactileConfig
from dexfactory.tactile.geometry import PartsByKind, Primitive, object_arrays, stack_object_arrays
from dexfactory.tactile.render import TactileFrame, render_batch, summarize, to_rgb, to_uint8


def __getattr__(name: str):
    """MuJoCo-facing helpers load on first use, so array-only users (benchmarks) skip mujoco."""
    if name in ("render_from_mujoco", "render_grasps", "sensor_specs"):
        from dexfactory.tactile import mujoco_io

        return getattr(mujoco_io, name)
    raise AttributeError(f"module 'dexfactory.tactile' has no attribute {name!r}")


__all__ = [
    "DEFAULT_STIFFNESS",
    "PartsByKind",
    "Primitive",
    "TactileConfig",
    "TactileFrame",
    "object_arrays",
    "render_batch",
    "render_from_mujoco",
    "render_grasps",
    "sensor_specs",
    "stack_object_arrays",
    "summarize",
    "to_rgb",
    "to_uint8",
]
