"""Sensor health on synthetic streams with injected faults: flat-line, saturation, dropout."""

from __future__ import annotations

import numpy as np
import pytest

from dexfactory.errors import DataError
from dexfactory.tactile.health import HealthThresholds, sensor_health

RATE = 30.0


def live_stream(frames: int = 120, seed: int = 0) -> np.ndarray:
    """A raw DIGIT-like uint8 RGB stream: a background plus sensor noise of a few levels."""
    rng = np.random.default_rng(seed)
    background = np.array([105, 115, 128], np.int16)
    noise = rng.integers(-3, 4, size=(frames, 24, 32, 3))
    return np.clip(background + noise, 0, 255).astype(np.uint8)


def stamps(frames: int) -> np.ndarray:
    return np.arange(frames) / RATE


def test_a_live_stream_is_healthy():
    health = sensor_health(live_stream(), stamps(120), RATE)
    assert health.healthy, health.reasons
    assert health.dropout_fraction == 0 and not health.flat_line and health.saturation_fraction == 0
    assert health.as_dict()["reasons"] == []


def test_flat_line_is_detected():
    frames = live_stream()
    frames[40:80] = frames[40]  # frozen driver: 40 identical frames (> 1 s at 30 Hz)
    health = sensor_health(frames, stamps(120), RATE)
    assert health.flat_line and health.longest_flat_run == 40
    assert health.flat_fraction == pytest.approx(40 / 120)
    assert not health.healthy and "flat-line" in health.reasons[0]
    short = live_stream()
    short[40:50] = short[40]  # a 10-frame freeze is under the 30-frame window
    assert not sensor_health(short, stamps(120), RATE).flat_line


def test_saturation_is_measured():
    frames = live_stream()
    frames[:, :6] = 255  # a quarter of the rows blown out in every frame
    health = sensor_health(frames, stamps(120), RATE)
    assert health.saturation_fraction == pytest.approx(0.25)
    assert not health.healthy and any("saturation" in r for r in health.reasons)


def test_dropout_from_blank_frames_and_timestamp_gaps():
    frames = live_stream()
    frames[10] = 0  # a black frame: no data
    t = stamps(120)
    assert sensor_health(frames, t, RATE).dropout_fraction == pytest.approx(1 / 120)
    assert sensor_health(frames, t, RATE).healthy, "1 of 120 frames is under the 2 % rule"
    t_gap = t.copy()
    t_gap[60:] += 3 / RATE  # three frames never arrived
    health = sensor_health(frames, t_gap, RATE)
    assert health.missing_frames == 3 and health.expected_frames == 123
    assert health.dropout_fraction == pytest.approx(4 / 123)
    assert not health.healthy and "dropout" in health.reasons[0]


def test_dropout_two_percent_threshold():
    frames = live_stream(100)
    frames[[5, 50]] = 0
    assert sensor_health(frames, stamps(100), RATE).healthy, "exactly 2 % is allowed"
    frames[70] = 0
    assert not sensor_health(frames, stamps(100), RATE).healthy


def test_nan_and_missing_frames_in_float_streams():
    frames = live_stream(60).astype(np.float32) / 255.0
    frames[3] = np.nan
    listed = list(frames)
    listed[7] = None
    health = sensor_health(listed, None, RATE)
    assert health.missing_frames == 1 and health.invalid_frames == 1
    assert health.dropout_fraction == pytest.approx(2 / 60)


def test_out_of_order_timestamps_count_as_dropout():
    t = stamps(120)
    t[50] = t[49]
    assert sensor_health(live_stream(), t, RATE).invalid_frames == 1


def test_depth_maps_zero_means_no_contact_not_dropout():
    depth = np.zeros((90, 24, 32), np.uint8)
    depth[30:60, 8:16, 10:20] = np.random.default_rng(1).integers(20, 40, size=(30, 8, 10))
    health = sensor_health(depth, stamps(90), RATE)
    assert health.dropout_fraction == 0 and not health.flat_line and health.healthy
    depth[30:60] = depth[30]  # a constant non-zero reading for 30 frames: stuck
    assert sensor_health(depth, stamps(90), RATE).flat_line


def test_thresholds_and_bad_input():
    frames = live_stream()
    frames[40:80] = frames[40]
    assert sensor_health(frames, stamps(120), RATE, thresholds=HealthThresholds(flat_window=60)).healthy
    with pytest.raises(DataError, match="timestamps"):
        sensor_health(frames, stamps(10), RATE)
    with pytest.raises(DataError, match="frames must be"):
        sensor_health(np.zeros((5, 4)), None, RATE)
    with pytest.raises(DataError, match="missing"):
        sensor_health([None, None], None, RATE)
