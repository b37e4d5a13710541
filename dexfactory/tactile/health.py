"""Tactile sensor health for real and sim streams alike: flat-line, saturation, dropout.

The first seed asks for dashboards that "detect flat-line or saturated readings" and for QA
that removes episodes with "tactile sensor dropout > 2% of frames". These checks run on a
stream of frames of one sensor, either raw/proxy images (T, H, W, 3) or depth/contact maps
(T, H, W), uint8 or float, with optional capture timestamps:

- **dropout**: frames that are missing (``None`` in a list, or implied by timestamp gaps longer
  than 1.5 periods of ``expected_rate_hz``), unreadable (NaN/inf), out of order (timestamp not
  increasing) or blank (all zero; for images only, where black means no data — in a depth map
  zero just means no contact). ``dropout_fraction`` = bad / expected frames.
- **flat-line**: runs of at least ``flat_window`` frames (default 1 s at 30 Hz) with no change
  (max |frame difference| <= ``flat_tol``). A live sensor is never bit-identical frame to frame;
  a frozen driver or a dead camera is. In depth maps, runs of all-zero frames (no contact) are
  not flat-lines. Noise-free sim streams are flat whenever nothing moves: give sim DIGIT streams
  the ``digit`` noise preset (``dexfactory.tactile.noise``) to make them sensor-like.
- **saturation**: fraction of values at full scale (255 for uint8, ``full_scale`` for floats).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pydantic

from dexfactory.errors import DataError


class HealthThresholds(pydantic.BaseModel):
    """When a stream counts as healthy. Defaults: the first seed's 2 % dropout rule."""

    model_config = pydantic.ConfigDict(frozen=True, extra="forbid")

    max_dropout: float = pydantic.Field(0.02, ge=0, le=1, description="fraction of expected frames")
    max_saturation: float = pydantic.Field(0.05, ge=0, le=1, description="fraction of values at full scale")
    max_flat_fraction: float = pydantic.Field(0.0, ge=0, le=1, description="fraction of frames inside flat-line runs")
    flat_window: int = pydantic.Field(30, ge=2, description="frames without change that make a flat-line")
    flat_tol: float = pydantic.Field(0.0, ge=0, description="largest change still counted as 'no change'")


@dataclass(frozen=True)
class SensorHealth:
    """Health features of one sensor stream."""

    n_frames: int  # frames received (incl. unreadable ones)
    expected_frames: int  # n_frames + frames missing from timestamp gaps
    missing_frames: int  # from timestamp gaps and None entries
    invalid_frames: int  # NaN/inf, blank, or out-of-order
    dropout_fraction: float
    flat_line: bool  # any run of >= flat_window unchanged frames
    flat_fraction: float  # fraction of frames inside such runs
    longest_flat_run: int  # frames
    saturation_fraction: float
    healthy: bool
    reasons: tuple[str, ...]  # why not healthy (empty when healthy)

    def as_dict(self) -> dict:
        """JSON-friendly view (for QA reports and the coverage dashboard).

        Returns:
          dict of plain Python values.
        """
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


def _stack(frames) -> tuple[np.ndarray, np.ndarray]:
    """Frames as one array plus a mask of entries that were ``None`` (missing)."""
    if isinstance(frames, np.ndarray):
        return frames, np.zeros(len(frames), bool)
    frames = list(frames)
    present = [f for f in frames if f is not None]
    if not present:
        raise DataError("sensor_health: every frame is missing (None); nothing to check")
    shape = np.shape(present[0])
    dtype = np.asarray(present[0]).dtype
    out = np.zeros((len(frames),) + shape, dtype)
    missing = np.zeros(len(frames), bool)
    for i, f in enumerate(frames):
        if f is None:
            missing[i] = True
            continue
        if np.shape(f) != shape:
            raise DataError(f"sensor_health: frame {i} has shape {np.shape(f)}, the first frame {shape}")
        out[i] = f
    return out, missing


def _runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """(start, length) of each run of True."""
    runs, start = [], None
    for i, flag in enumerate(flags):
        if flag and start is None:
            start = i
        elif not flag and start is not None:
            runs.append((start, i - start))
            start = None
    if start is not None:
        runs.append((start, len(flags) - start))
    return runs


def sensor_health(
    frames,
    timestamps=None,
    expected_rate_hz: float = 30.0,
    *,
    thresholds: HealthThresholds | None = None,
    full_scale: float | None = None,
    zero_is_dropout: bool | None = None,
) -> SensorHealth:
    """Health of one sensor's stream ``frames`` (T, H, W[, 3]) (array, or list with ``None``).

    ``timestamps`` (T,) in seconds finds gaps (missing frames) at ``expected_rate_hz``.
    ``full_scale``: saturation level (default dtype max for integers, 1.0 for floats; pass the
    pad thickness for float depth maps in metres). ``zero_is_dropout``: count all-zero frames
    as dropouts (default: True for colour images, False for depth/contact maps).

    Args:
      frames: (T, H, W[, 3]) frames, or a list with ``None`` for missing ones.
      timestamps: (T,) s (None: no gap check).
      expected_rate_hz: the sensor's nominal rate.
      thresholds: flat-line, saturation and dropout limits.
      full_scale: the saturation level.
      zero_is_dropout: count all-zero frames as dropouts.

    Returns:
      A :class:`SensorHealth`.
    """
    thresholds = thresholds or HealthThresholds()
    data, missing_entry = _stack(frames)
    if data.ndim not in (3, 4) or len(data) == 0:
        raise DataError(f"sensor_health: frames must be (T, H, W) or (T, H, W, C) with T >= 1, got {data.shape}")
    if expected_rate_hz <= 0:
        raise DataError(f"sensor_health: expected_rate_hz must be positive, got {expected_rate_hz}")
    n = len(data)
    is_image = data.ndim == 4
    if zero_is_dropout is None:
        zero_is_dropout = is_image
    values = data.reshape(n, -1)
    floating = np.issubdtype(values.dtype, np.floating)
    if full_scale is None:
        full_scale = float(np.iinfo(values.dtype).max) if np.issubdtype(values.dtype, np.integer) else 1.0

    unreadable = ~np.isfinite(values).all(axis=1) if floating else np.zeros(n, bool)
    unreadable |= missing_entry
    blank = ~unreadable & ~np.any(values != 0, axis=1)
    bad = unreadable | (blank if zero_is_dropout else np.zeros(n, bool))

    gap_missing = 0
    if timestamps is not None:
        t = np.asarray(timestamps, float)
        if t.shape != (n,):
            raise DataError(f"sensor_health: timestamps must be ({n},) like the frames, got {t.shape}")
        dt = np.diff(t)
        period = 1.0 / expected_rate_hz
        gaps = dt > 1.5 * period
        gap_missing = int(np.sum(np.maximum(np.rint(dt[gaps] / period) - 1, 0)))
        bad[1:] |= dt <= 0  # out-of-order or duplicated timestamps
    missing = int(missing_entry.sum()) + gap_missing
    invalid = int(bad.sum() - missing_entry.sum())
    expected = n + gap_missing
    dropout = (missing + invalid) / expected

    # Flat-line: consecutive readable frames that do not change.
    readable = ~unreadable
    as_float = values.astype(np.float64)
    change = np.full(max(n - 1, 0), np.inf)
    both = readable[1:] & readable[:-1]
    if both.any():
        change[both] = np.abs(as_float[1:][both] - as_float[:-1][both]).max(axis=1)
    unchanged = change <= thresholds.flat_tol
    if not is_image:
        unchanged &= ~(blank[1:] & blank[:-1])  # constant "no contact" is not a fault in a map
    flat_frames = np.zeros(n, bool)
    longest = 0
    for start, length in _runs(unchanged):
        frames_in_run = length + 1
        longest = max(longest, frames_in_run)
        if frames_in_run >= thresholds.flat_window:
            flat_frames[start : start + frames_in_run] = True
    flat_fraction = float(flat_frames.mean())

    good = values[readable]
    saturation = float(np.mean(good >= full_scale)) if good.size else 0.0

    reasons = []
    if dropout > thresholds.max_dropout:
        reasons.append(f"dropout {dropout:.1%} > {thresholds.max_dropout:.1%} ({missing} missing, {invalid} invalid)")
    if saturation > thresholds.max_saturation:
        reasons.append(f"saturation {saturation:.1%} > {thresholds.max_saturation:.1%}")
    if flat_fraction > thresholds.max_flat_fraction:
        reasons.append(f"flat-line: {flat_fraction:.1%} of frames in runs of >= {thresholds.flat_window} unchanged frames")
    return SensorHealth(
        n_frames=n,
        expected_frames=expected,
        missing_frames=missing,
        invalid_frames=invalid,
        dropout_fraction=float(dropout),
        flat_line=bool(flat_frames.any()),
        flat_fraction=flat_fraction,
        longest_flat_run=int(longest),
        saturation_fraction=saturation,
        healthy=not reasons,
        reasons=tuple(reasons),
    )
