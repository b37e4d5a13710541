"""Analytic grasp metrics against known force-closure results."""

import numpy as np
import pytest

from dexfactory.validate import metrics as M

R = 0.03


def pinch():
    p = np.array([[R, 0, 0], [-R, 0, 0]])
    return p, -p / R


def single():
    p, n = pinch()
    return p[:1], n[:1]


def equator3():
    a = np.deg2rad([0.0, 120.0, 240.0])
    p = np.stack([R * np.cos(a), R * np.sin(a), np.zeros(3)], 1)
    return p, -p / R


def test_antipodal_pinch_resists_six_pushes_and_soft_fingers_give_q1():
    p, n = pinch()
    assert M.qp_residual(p, n, mu=0.6) < 1e-3
    assert M.q1_epsilon(p, n, mu=0.6, torsional=0.02) > 0.05
    # Two frictional point contacts cannot resist a torque about the line joining them.
    assert M.q1_epsilon(p, n, mu=0.6, torsional=0.0) == 0.0
    # Without friction only the pushes along the pinch axis can be cancelled.
    per_push = M.qp_residual(p, n, mu=0.0, per_push=True)
    np.testing.assert_allclose(per_push, [0, 0, 1, 1, 1, 1], atol=1e-4)


def test_single_contact_is_not_force_closure():
    p, n = single()
    assert M.qp_residual(p, n, mu=0.6) > 0.5
    assert M.q1_epsilon(p, n, mu=0.6, torsional=0.02) == 0.0


def test_three_contacts_on_equator_need_friction():
    p, n = equator3()
    assert M.qp_residual(p, n, mu=0.6) < 1e-3
    assert M.q1_epsilon(p, n, mu=0.6) > 0.1
    # Frictionless: normals all pass through the centre and lie in the equator plane.
    assert M.qp_residual(p, n, mu=0.0) > 0.99
    assert M.q1_epsilon(p, n, mu=0.0) == 0.0
    # More friction -> better quality.
    assert M.q1_epsilon(p, n, mu=0.6) > M.q1_epsilon(p, n, mu=0.2) > 0.0


def test_q1_is_scale_invariant_and_grows_with_contacts():
    p, n = equator3()
    assert M.q1_epsilon(p, n, mu=0.5) == pytest.approx(M.q1_epsilon(3 * p, n, mu=0.5), rel=1e-6)
    octa = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float) * R
    assert M.q1_epsilon(octa, -octa / R, mu=0.5) > M.q1_epsilon(p, n, mu=0.5)


def test_batched_and_masked_equal_single():
    grasps = [pinch(), single(), equator3()]
    k = 3
    P = np.zeros((3, k, 3))
    N = np.tile([0.0, 0.0, 1.0], (3, k, 1))
    mask = np.zeros((3, k), bool)
    for i, (p, n) in enumerate(grasps):
        P[i, : len(p)], N[i, : len(n)], mask[i, : len(p)] = p, n, True
        P[i, len(p):] = [0.5, 0.5, 0.5]  # garbage in padding must not matter
    batched = M.qp_residual(P, N, mu=0.6, mask=mask)
    singles = [M.qp_residual(p, n, mu=0.6) for p, n in grasps]
    np.testing.assert_allclose(batched, singles, atol=1e-4)
    q1b = M.q1_epsilon(P, N, mu=0.6, mask=mask)
    q1s = [M.q1_epsilon(p, n, mu=0.6) for p, n in grasps]
    np.testing.assert_allclose(q1b, q1s, rtol=1e-6)


def test_balanced_forces_squeeze_in_equilibrium_inside_cones():
    p, n = equator3()
    f, moment, res = M.balanced_contact_forces(p, n, mu=0.6, normal_floor=1.0)
    assert res < 1e-4
    fn = np.sum(f * n, axis=1)
    ft = np.linalg.norm(f - fn[:, None] * n, axis=1)
    assert np.all(fn >= 1.0 - 1e-4)
    assert np.all(ft <= 0.6 * fn + 1e-5)
    np.testing.assert_allclose(f.sum(axis=0), 0.0, atol=1e-4)
    p1, n1 = single()
    assert M.balanced_contact_forces(p1, n1, mu=0.6)[2] > 0.9


def test_cone_projection_is_feasible_and_idempotent():
    import jax.numpy as jnp

    rng = np.random.default_rng(0)
    x = jnp.asarray(rng.normal(size=(200, 3)), jnp.float32)
    for floor in (0.0, 0.7):
        y = M._project_floored_cone(x, floor)
        a, b = np.asarray(y[:, 0]), np.linalg.norm(np.asarray(y[:, 1:]), axis=1)
        assert np.all(b <= a + 1e-5) and np.all(a >= floor - 1e-6)
        np.testing.assert_allclose(np.asarray(M._project_floored_cone(y, floor)), np.asarray(y), atol=1e-5)
        # projection is never farther than any feasible point we know of
        feasible = np.tile([floor + 1.0, 0.0, 0.0], (200, 1))
        assert np.all(np.linalg.norm(np.asarray(y - x), axis=1) <= np.linalg.norm(feasible - np.asarray(x), axis=1) + 1e-5)


def test_count_bits_and_penetration():
    d = np.array([[0.001, 0.01, -0.002, 0.003], [0.05, 0.05, 0.05, 0.05]])
    np.testing.assert_array_equal(M.contact_count(d), [2, 0])
    np.testing.assert_array_equal(M.finger_contact_bits(d, [[0], [1], [2, 3]]), [0b101, 0])
    np.testing.assert_allclose(M.max_penetration(d), [0.002, 0.0])
