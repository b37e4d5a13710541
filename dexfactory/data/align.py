"""Aligning multi-rate streams to the common control timeline (the recorder's and sim episodes' rule).

Continuous signals (joint states at 100 Hz, the human pose at 60 Hz) are linearly interpolated
at each tick; frames (camera and tactile images, 30 Hz) take the latest frame at or before the
tick, as a policy running at that tick would have seen.
"""

from __future__ import annotations

import numpy as np


def interpolate_to(t: np.ndarray, src_t: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Linear interpolation of ``values`` (N, ...) sampled at ``src_t`` (N,) onto ticks ``t`` (T,).

    Args:
      t: target times, s.
      src_t: increasing source times, s.
      values: samples, leading axis over ``src_t``.

    Returns:
      (T, ...) float64; ticks outside the source span take the nearest end sample.
    """
    values = np.asarray(values, np.float64)
    flat = values.reshape(len(values), -1)
    out = np.stack([np.interp(t, src_t, flat[:, j]) for j in range(flat.shape[1])], axis=1)
    return out.reshape((len(t),) + values.shape[1:])


def latest_at(t: np.ndarray, frame_t: np.ndarray, frames) -> np.ndarray:
    """Per tick, the latest frame at or before it (the first frame before any has arrived).

    Args:
      t: target times (T,), s.
      frame_t: increasing frame times (N,), s.
      frames: N frames (a list or an array with leading axis N).

    Returns:
      (T, ...) array of frames.
    """
    idx = np.clip(np.searchsorted(frame_t, np.asarray(t) + 1e-9, side="right") - 1, 0, len(frames) - 1)
    return np.asarray(frames if isinstance(frames, np.ndarray) else np.stack(frames))[idx]
