"""Noise/degradation presets: `none` is the identity, worn gel blurs, drifts and kills taxels."""

from __future__ import annotations

import jax
import numpy as np
import pytest

from dexfactory.errors import ConfigError, UnknownNameError
from dexfactory.tactile import TactileConfig
from dexfactory.tactile.noise import TactileNoise, apply_noise, degrade_frame, gel_blur, load_noise_preset
from dexfactory.tactile.render import summarize


def sphere_stream(frames: int = 12) -> np.ndarray:
    """(T, S=2, H, W) depth maps: a 10 mm sphere pressed 1 mm into sensor 0, nothing on sensor 1."""
    config = TactileConfig()
    xs = (np.arange(config.width) + 0.5) / config.width * 0.02 - 0.01
    ys = 0.008 - (np.arange(config.height) + 0.5) / config.height * 0.016
    X, Y = np.meshgrid(xs, ys)
    depth = np.clip(np.sqrt(np.maximum(1e-4 - X**2 - Y**2, 0)) - 0.009, 0, None).astype(np.float32)
    out = np.zeros((frames, 2, config.height, config.width), np.float32)
    out[:, 0] = depth
    return out


@pytest.mark.parametrize("name", ["none", "digit", "worn_gel"])
def test_presets_load_by_name(name):
    preset = load_noise_preset(name)
    assert preset.name == name
    assert preset.is_identity == (name == "none")


def test_none_leaves_the_depth_unchanged():
    depth = sphere_stream()
    out = np.asarray(apply_noise(depth, load_noise_preset("none"), jax.random.key(0), time_axis=0))
    assert np.array_equal(out, depth)


def test_worn_gel_changes_the_image_reproducibly():
    depth = sphere_stream()
    preset = load_noise_preset("worn_gel")
    a = np.asarray(apply_noise(depth, preset, jax.random.key(0), time_axis=0))
    b = np.asarray(apply_noise(depth, preset, jax.random.key(0), time_axis=0))
    c = np.asarray(apply_noise(depth, preset, jax.random.key(1), time_axis=0))
    assert a.shape == depth.shape and a.dtype == np.float32
    assert np.array_equal(a, b), "same key, same degradation"
    assert not np.array_equal(a, c), "another key, another draw"
    assert np.abs(a - depth).max() > 1e-4
    assert a.min() >= 0 and a.max() <= TactileConfig().thickness


def test_blur_spreads_the_patch_and_keeps_its_volume():
    depth = sphere_stream(1)[0, 0]
    blurred = np.asarray(gel_blur(depth, 0.0008))
    assert blurred.max() < depth.max()
    assert (blurred > 1e-6).sum() > (depth > 1e-6).sum()
    assert blurred.sum() == pytest.approx(depth.sum(), rel=1e-4)  # patch away from the edges


def test_dead_taxels_are_fixed_over_time_and_drift_wanders():
    config = TactileConfig()
    full = np.full((40, 1, config.height, config.width), 0.001, np.float32)
    dead_only = TactileNoise(dead_fraction=0.1)
    out = np.asarray(apply_noise(full, dead_only, jax.random.key(2), time_axis=0))
    dead = out == 0
    assert 0.05 < dead[0].mean() < 0.15
    assert (dead == dead[:1]).all(), "the same taxels are dead in every frame"
    drift_only = TactileNoise(drift_step=1e-5)
    drifted = np.asarray(apply_noise(full, drift_only, jax.random.key(3), time_axis=0))
    offsets = drifted[:, 0].mean(axis=(-2, -1)) - 0.001
    assert np.ptp(drifted[0]) < 1e-9, "one offset per sensor and frame"
    steps = np.diff(offsets)
    assert np.std(steps) == pytest.approx(1e-5, rel=0.4)
    assert np.abs(offsets[-1]) > 0 and not np.allclose(offsets, offsets[0])


def test_degrade_frame_recomputes_contact_and_force():
    config = TactileConfig()
    depth = sphere_stream(1)[0]
    size = np.broadcast_to(np.asarray(config.pad_size, np.float32), (2, 2))
    frame = summarize(depth, size, config.contact_threshold, config.stiffness)
    worn = degrade_frame(frame, load_noise_preset("worn_gel"), jax.random.key(0), config).numpy()
    assert worn.contact[0].sum() != frame.contact[0].sum()
    assert worn.force[0] != pytest.approx(float(frame.force[0]), rel=1e-6)
    same = degrade_frame(frame, load_noise_preset("none"), jax.random.key(0), config).numpy()
    assert np.array_equal(same.depth, np.asarray(frame.depth)) and np.array_equal(same.force, np.asarray(frame.force))


def test_bad_presets_raise_clear_errors(tmp_path):
    with pytest.raises(UnknownNameError, match="worn_gel"):
        load_noise_preset("no_such_preset")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nblur_sigma: -1\n")
    with pytest.raises(ConfigError, match="blur_sigma"):
        load_noise_preset(bad)
    custom = tmp_path / "custom.yaml"
    custom.write_text("name: custom\ntaxel_noise: 0.00001\n")
    assert load_noise_preset(custom).taxel_noise == 1e-5
