"""Batch sizes for compiled (JAX / MJX) calls: pad a varying row count to one of a few sizes.

Every distinct input shape of a jitted function costs a compile (seconds on a GPU, tens of
seconds on a 2-core CPU), while the row counts that reach it vary chunk to chunk. These helpers
choose padded sizes so a call site sees a handful of shapes; padding repeats the last real row
(valid input, results dropped). :func:`to_device` copies host arrays to the device without a
compile. They sit at the package's lowest layer (numpy; JAX imported lazily) because the
engines (``sim``), stage 1 and 2 (``synth``) and tactile all use them.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np


def bucket(w: int, minimum: int = 64) -> int:
    """The padded batch size for ``w`` worlds: the least of 2^k and 3 * 2^(k-2) that fits and
    is at least ``minimum`` (padding under half the batch, a handful of compiled sizes).

    Args:
      w: the real row count.
      minimum: the smallest size returned.

    Returns:
      The padded size (>= ``w``).
    """
    w = max(int(w), int(minimum), 1)
    pow2 = 1 << (w - 1).bit_length()
    return pow2 * 3 // 4 if pow2 >= 4 and pow2 * 3 // 4 >= w else pow2


def padded_batches(n: int, minimum: int, maximum: int) -> Iterator[tuple[np.ndarray, int]]:
    """Batches of one size covering ``n`` rows: the least of ``minimum`` * 4^k that fits, or
    slices of ``maximum``. Batches take at most three sizes per call site (4x padding at worst).

    Args:
      n: the real row count.
      minimum: the smallest batch size.
      maximum: the largest batch size (larger ``n`` is sliced).

    Returns:
      An iterator of ``(index, keep)``: ``index`` the row indices of the batch (the last row
      repeated as padding), ``keep`` how many leading results are real.
    """
    rows = int(minimum)
    while rows < n and rows < maximum:
        rows *= 4
    rows = min(rows, int(maximum))
    for start in range(0, n, rows):
        yield np.arange(start, start + rows).clip(max=n - 1), min(rows, n - start)


def fixed_batches(n: int, size: int) -> Iterator[tuple[np.ndarray, int]]:
    """Batches of exactly ``size`` rows covering ``n`` rows, the last one padded.

    Args:
      n: the real row count.
      size: the batch size of every call.

    Returns:
      An iterator of ``(index, keep)`` as :func:`padded_batches`.
    """
    for start in range(0, n, size):
        idx = np.arange(start, min(start + size, n))
        yield np.concatenate([idx, np.full(size - len(idx), idx[-1])]), len(idx)


def to_device(x, dtype=None):
    """``x`` (array-like) as a JAX array on the default device, converted to ``dtype`` on the host.

    ``jax.device_put`` rather than ``jnp.asarray``: outside a trace ``jnp.asarray(ndarray)``
    runs a one-op program (``stage`` or ``convert_element_type``) that XLA compiles once per
    shape and dtype, which on a GPU job was most of its compiles.

    Args:
      x: a numpy array, scalar or nested list (a JAX array passes through unchanged).
      dtype: the dtype to convert to first (default: ``x``'s; float64 becomes float32 unless
        JAX runs with x64, as ``jnp.asarray`` would make it).

    Returns:
      The device array.
    """
    import jax  # lazy: this module is numpy-only for its other users

    if isinstance(x, jax.Array) and (dtype is None or x.dtype == np.dtype(dtype)):
        return x
    return jax.device_put(np.asarray(x, dtype=dtype))
