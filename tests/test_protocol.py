"""One validation protocol (dexfactory.protocol): every stage's physics numbers derive from it."""

import numpy as np

from dexfactory.protocol import PhysicsOptions, ValidationProtocol
from dexfactory.randomize import draw, load_preset, nominal
from dexfactory.synth.config import SynthConfig, load_config


def test_nominal_worlds_and_draws_default_to_the_protocols_physics():
    physics = PhysicsOptions()
    w = nominal(3)
    assert np.all(w.friction == physics.friction[0]) and np.all(w.object_mass == physics.object_mass)
    d = draw(load_preset("none"), 3, seed=0)
    assert np.all(d.friction == physics.friction[0]) and np.all(d.object_mass == physics.object_mass)
    assert physics.qp_friction() == (physics.friction[0], physics.friction[1])


def test_the_job_config_carries_the_protocol_in_its_hash(tmp_path):
    base = SynthConfig()
    assert base.protocol == ValidationProtocol()
    path = tmp_path / "job.yaml"
    path.write_text("protocol:\n  physics:\n    friction: [0.4, 0.02, 0.0001]\n  max_translation: 0.03\n")
    changed = load_config(path)
    assert changed.protocol.physics.qp_friction() == (0.4, 0.02)
    assert changed.protocol.max_translation == 0.03
    assert changed.hashed() != base.hashed()
    assert "qp_friction" not in base.align.model_dump() and "friction" not in base.refine.model_dump()


def test_stage_one_qp_friction_follows_the_protocol():
    """The stage-1 filter's QP residual grows when the protocol's friction drops."""
    from dexfactory.synth.align import AlignConfig, _accept

    rng = np.random.default_rng(0)
    n = 4
    pts = rng.normal(size=(n, 3, 3)) * 0.02
    nrm = -pts / np.linalg.norm(pts, axis=-1, keepdims=True)  # into a ball at the origin
    out = {"t": np.zeros((n, 3)), "surface_points": pts, "surface_normals": nrm, "contact_error": np.zeros(n),
           "normal_error": np.zeros(n), "penetration": np.zeros(n)}
    mask = np.ones((n, 3), bool)
    cfg = AlignConfig()
    _, high = _accept(out, mask, cfg, ValidationProtocol().physics.qp_friction())
    _, low = _accept(out, mask, cfg, (0.05, 0.0))
    assert np.all(low >= high - 1e-6) and np.any(low > high + 1e-3)


def test_an_old_per_stage_friction_points_at_the_protocol(tmp_path):
    import pytest

    from dexfactory.errors import ConfigError

    path = tmp_path / "old.yaml"
    path.write_text("refine:\n  friction: 0.5\n")
    with pytest.raises(ConfigError, match=r"old.yaml.*protocol.physics.friction"):
        load_config(path)
