"""Noise and degradation of tactile depth maps: worn-gel blur, offset drift, noise, dead taxels.

Presets live in ``randomization/tactile/<name>.yaml`` (``none``, ``digit``, ``worn_gel``) and are
loaded by name with :func:`load_noise_preset`. All functions are pure: the randomness comes
from an explicit ``jax.random`` key, so the same key gives the same degraded frames.

Model, applied in this order to depth maps (..., H, W) in metres:

1. gel blur: a worn gel spreads an indentation; Gaussian blur of std ``blur_sigma`` (m);
2. offset drift: a slowly wandering baseline (temperature, gel creep), a Gaussian random walk
   with per-frame step ``drift_step`` (m) along the time axis, starting from an offset of std
   ``offset_std`` (m); one offset per sensor;
3. per-taxel noise: white Gaussian noise of std ``taxel_noise`` (m), every taxel, every frame;
4. dead taxels: a fixed fraction ``dead_fraction`` of each sensor's taxels reads 0 always;

then the result is clipped to [0, thickness].
"""

from __future__ import annotations

from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pydantic

from dexfactory.resources import resolve
from dexfactory.tactile.config import TactileConfig
from dexfactory.tactile.render import TactileFrame, summarize
from dexfactory.yamlconfig import load_model


class TactileNoise(pydantic.BaseModel):
    """A noise/degradation preset (``randomization/tactile/<name>.yaml``); all lengths in m."""

    model_config = pydantic.ConfigDict(frozen=True, extra="forbid")

    name: str = "custom"
    description: str = ""
    blur_sigma: float = pydantic.Field(0.0, ge=0, le=0.01, description="m; Gaussian gel blur std")
    offset_std: float = pydantic.Field(0.0, ge=0, le=0.003, description="m; initial baseline offset std")
    drift_step: float = pydantic.Field(0.0, ge=0, le=0.001, description="m per frame; random-walk step std")
    taxel_noise: float = pydantic.Field(0.0, ge=0, le=0.003, description="m; per-taxel white noise std")
    dead_fraction: float = pydantic.Field(0.0, ge=0, le=1, description="fraction of taxels stuck at 0")

    @property
    def is_identity(self) -> bool:
        """True when the preset changes nothing (``none``)."""
        return not (self.blur_sigma or self.offset_std or self.drift_step or self.taxel_noise or self.dead_fraction)


def load_noise_preset(name_or_path: str | Path = "none", **overrides) -> TactileNoise:
    """A preset by name (``none``, ``digit``, ``worn_gel``) or a path to a YAML file.

    Args:
      name_or_path: a preset name or a YAML path.
      **overrides: field values that win over the file's.

    Returns:
      The :class:`TactileNoise`.
    """
    path = resolve("randomization", name_or_path, subdir="tactile")
    return load_model(path, TactileNoise, **overrides)


def _gaussian_kernel(sigma_taxels: float) -> np.ndarray:
    radius = max(1, int(np.ceil(3.0 * sigma_taxels)))
    x = np.arange(-radius, radius + 1, dtype=np.float64)
    kernel = np.exp(-0.5 * (x / sigma_taxels) ** 2)
    return (kernel / kernel.sum()).astype(np.float32)


def _blur_axis(depth: jax.Array, kernel: np.ndarray, axis: int) -> jax.Array:
    """Separable 1-D convolution along ``axis`` with edge padding (the gel continues)."""
    radius = len(kernel) // 2
    pad = [(0, 0)] * depth.ndim
    pad[axis] = (radius, radius)
    padded = jnp.pad(depth, pad, mode="edge")
    n = depth.shape[axis]
    out = jnp.zeros_like(depth)
    for k, weight in enumerate(kernel):
        out = out + weight * jax.lax.slice_in_dim(padded, k, k + n, axis=axis)
    return out


def gel_blur(depth, sigma: float, pad_size=(0.020, 0.016)) -> jax.Array:
    """Gaussian blur of depth maps (..., H, W); ``sigma`` in m, taxel pitch from ``pad_size``.

    Args:
      depth: (..., H, W) depth maps, m.
      sigma: blur width, m.
      pad_size: (2,) pad extent, m.

    Returns:
      Blurred maps, same shape.
    """
    depth = jnp.asarray(depth, jnp.float32)
    if sigma <= 0:
        return depth
    height, width = depth.shape[-2:]
    out = _blur_axis(depth, _gaussian_kernel(sigma / (pad_size[0] / width)), depth.ndim - 1)
    return _blur_axis(out, _gaussian_kernel(sigma / (pad_size[1] / height)), depth.ndim - 2)


def apply_noise(depth, preset: TactileNoise, key: jax.Array, config: TactileConfig | None = None, *,
                time_axis: int | None = None, pad_size=None) -> jax.Array:
    """Degraded depth maps, same shape as ``depth`` (..., H, W).

    ``time_axis``: the axis of ``depth`` that is time (e.g. 0 for a (T, S, H, W) stream); the
    offset then drifts along it. Without it every frame is independent (offset only). Dead
    taxels are drawn once per sensor, i.e. shared along ``time_axis``.

    Args:
      depth: (..., H, W) depth maps, m.
      preset: the noise model.
      key: a JAX PRNG key.
      config: grid, threshold and stiffness (default ``TactileConfig()``).
      time_axis: the time axis of ``depth`` (None: independent frames).
      pad_size: (2,) or (S, 2) pad extent, m (default the config's).

    Returns:
      The degraded maps.
    """
    config = config or TactileConfig()
    depth = jnp.asarray(depth, jnp.float32)
    if preset.is_identity:
        return depth
    size = tuple(config.pad_size if pad_size is None else pad_size)
    k_offset, k_drift, k_noise, k_dead = jax.random.split(key, 4)
    out = gel_blur(depth, preset.blur_sigma, size)
    # One baseline per map, i.e. per everything except H, W (and time, which it drifts along).
    map_shape = list(depth.shape[:-2]) + [1, 1]
    if time_axis is not None:
        time_axis = time_axis % depth.ndim
        if time_axis >= depth.ndim - 2:
            raise ValueError("time_axis must be a leading axis, not H or W")
        sensor_shape = list(map_shape)
        sensor_shape[time_axis] = 1
    else:
        sensor_shape = map_shape
    if preset.offset_std or preset.drift_step:
        offset = preset.offset_std * jax.random.normal(k_offset, sensor_shape)
        if time_axis is not None and preset.drift_step:
            steps = preset.drift_step * jax.random.normal(k_drift, map_shape)
            offset = offset + jnp.cumsum(steps, axis=time_axis)
        out = out + offset
    if preset.taxel_noise:
        out = out + preset.taxel_noise * jax.random.normal(k_noise, depth.shape)
    if preset.dead_fraction:
        dead_shape = list(depth.shape)
        if time_axis is not None:
            dead_shape[time_axis] = 1
        dead = jax.random.uniform(k_dead, dead_shape) < preset.dead_fraction
        out = jnp.where(dead, 0.0, out)
    return jnp.clip(out, 0.0, config.thickness)


def degrade_frame(frame: TactileFrame, preset: TactileNoise, key: jax.Array, config: TactileConfig | None = None, *,
                  time_axis: int | None = None, pad_size=None) -> TactileFrame:
    """A frame whose depth went through :func:`apply_noise`, contact/force/centroid recomputed.

    Args:
      frame: the clean frame.
      preset: the noise model.
      key: a JAX PRNG key.
      config: grid, threshold and stiffness (default ``TactileConfig()``).
      time_axis: the time axis (see :func:`apply_noise`).
      pad_size: pad extents (default the config's).

    Returns:
      A new :class:`TactileFrame`.
    """
    config = config or TactileConfig()
    depth = apply_noise(frame.depth, preset, key, config, time_axis=time_axis, pad_size=pad_size)
    size = jnp.broadcast_to(jnp.asarray(config.pad_size if pad_size is None else pad_size, jnp.float32), depth.shape[:-2] + (2,))
    return summarize(depth, size, config.contact_threshold, config.stiffness)
