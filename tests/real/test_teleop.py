"""Teleoperation sources: 25-keypoint frames from VR (UDP live / file), glove, scripted operator."""

from __future__ import annotations

import socket
import time

import numpy as np
import pytest

from dexfactory.errors import ConfigError, DataError
from dexfactory.real.teleop import (
    GLOVE_18, GLOVE_22, N_KEYPOINTS, TIP_INDEX, GloveFrame, GloveSource, HumanHandFrame, RecordedSource,
    ScriptedOperator, UdpVRReceiver, save_recording,
)


def test_scripted_operator_stream_and_phases():
    op = ScriptedOperator(noise_mm=0.0, skill=1.0)
    frames, phases = op.episode("tip_pinch", np.array([0.0, 0.0, 0.2]))
    assert len(frames) == int(round(op.script.duration * 60))
    assert frames[0].keypoints.shape == (N_KEYPOINTS, 3) == (25, 3)
    assert phases[0] == "approach" and phases[-1] == "lift"
    assert np.isclose(frames[1].t - frames[0].t, 1 / 60)
    kp = frames[-1].keypoints
    # a tip pinch closes thumb onto index
    assert np.linalg.norm(kp[TIP_INDEX["thumb"]] - kp[TIP_INDEX["index"]]) < 0.02
    assert frames[-1].wrist_pos[2] > frames[0].wrist_pos[2] - 0.08 + 0.09     # lifted 10 cm


def test_noise_and_fatigue_raise_jitter():
    def jitter(op):
        frames, phases = op.episode("medium_wrap", np.zeros(3))
        hold = np.stack([f.keypoints for f, p in zip(frames, phases) if p == "hold"])
        return np.diff(hold, axis=0).std()

    fresh = ScriptedOperator(noise_mm=1.0, fatigue_per_episode=0.5, seed=1)
    j0 = jitter(fresh)
    for _ in range(6):
        fresh.episode("medium_wrap", np.zeros(3))
    assert jitter(fresh) > 1.5 * j0
    fresh.rest()
    assert fresh.fatigue == 0.0
    with pytest.raises(ConfigError):
        ScriptedOperator(skill=1.5)


def test_recorded_file_roundtrip(tmp_path):
    frames, _ = ScriptedOperator(seed=2).episode("tripod", np.zeros(3))
    path = save_recording(tmp_path / "vr.npz", frames)
    src = RecordedSource(path)
    assert abs(src.rate_hz - 60.0) < 0.5
    got = src.poll(0.5)
    assert len(got) == 31 and np.allclose(got[-1].keypoints, frames[30].keypoints)
    np.savez(tmp_path / "bad.npz", t=np.zeros(3))
    with pytest.raises(DataError, match="bad.npz"):
        RecordedSource(tmp_path / "bad.npz")


def test_live_udp_stream():
    rx = UdpVRReceiver(port=0)
    try:
        frames, _ = ScriptedOperator(seed=3).episode("tripod", np.zeros(3))
        tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        for f in frames[:10]:
            tx.sendto(UdpVRReceiver.encode(f), rx.address)
        tx.close()
        got = []
        deadline = time.time() + 3.0
        while len(got) < 10 and time.time() < deadline:
            got += rx.poll(1e9)
            time.sleep(0.01)
        assert len(got) == 10
        np.testing.assert_allclose(got[3].keypoints, frames[3].keypoints, atol=1e-6)
    finally:
        rx.close()


@pytest.mark.parametrize("layout", [GLOVE_18, GLOVE_22])
def test_glove_source(layout):
    n = len(layout)
    assert 18 <= n <= 22
    frames = [GloveFrame(k / 100.0, np.full(n, 0.02 * k)) for k in range(50)]
    src = GloveSource(frames, layout)
    out = src.poll(0.1)
    assert len(out) == 11 and out[0].keypoints.shape == (25, 3)
    # flexing moves the index tip towards the palm side (+z of the wrist frame)
    assert src._frames[-1].keypoints[TIP_INDEX["index"], 2] > src._frames[0].keypoints[TIP_INDEX["index"], 2]
    with pytest.raises(DataError):
        GloveSource([GloveFrame(0.0, np.zeros(n + 1))], layout)
    with pytest.raises(ConfigError):
        GloveSource(frames, layout[:10])


def test_frame_vector_roundtrip():
    f = HumanHandFrame(1.0, np.arange(75.0).reshape(25, 3), np.ones(3), np.array([1.0, 0, 0, 0]))
    g = HumanHandFrame.from_vector(1.0, f.as_vector())
    np.testing.assert_allclose(g.keypoints, f.keypoints)
