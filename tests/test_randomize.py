"""Randomisation presets: loading, validation errors, per-world draws."""

import numpy as np
import pytest

from dexfactory.errors import ConfigError, UnknownNameError
from dexfactory.randomize import draw, load_preset


def test_default_preset_has_the_seed_ranges():
    p = load_preset("default")
    assert (p.object_scale.min, p.object_scale.max) == (0.8, 1.2)
    assert (p.friction.min, p.friction.max) == (0.3, 1.0)
    assert (p.table_height.min, p.table_height.max) == (-0.05, 0.05)
    for field in ("object_mass", "actuator_gain", "joint_damping", "camera_pos_noise", "light_intensity"):
        assert getattr(p, field) is not None


def test_draws_are_per_world_in_range_and_seeded():
    p = load_preset("default")
    a, b = draw(p, 500, seed=3), draw(p, 500, seed=3)
    assert np.array_equal(a.friction, b.friction)
    assert a.friction.min() >= 0.3 and a.friction.max() <= 1.0 and a.friction.std() > 0.1
    assert not np.array_equal(a.friction, draw(p, 500, seed=4).friction)


def test_none_preset_is_nominal():
    w = draw(load_preset("none"), 10, seed=0, friction=0.6, object_mass=0.1)
    assert np.all(w.friction == 0.6) and np.all(w.object_mass == 0.1) and np.all(w.actuator_gain == 1.0)


def test_min_greater_than_max_is_a_clear_error(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nfriction: {min: 1.0, max: 0.3}\n")
    with pytest.raises(ConfigError, match=r"bad.yaml.*friction.*greater than max"):
        load_preset(bad)


def test_unknown_preset_lists_known_ones():
    with pytest.raises(UnknownNameError, match="default"):
        load_preset("nonexistent_preset")


def test_a_folder_named_like_a_preset_does_not_shadow_it(tmp_path, monkeypatch):
    from dexfactory.resources import resolve

    (tmp_path / "default").mkdir()
    monkeypatch.chdir(tmp_path)
    assert resolve("randomization", "default").name == "default.yaml"  # the shipped preset
    assert resolve("randomization", "./default") == tmp_path / "default"  # a path says so
