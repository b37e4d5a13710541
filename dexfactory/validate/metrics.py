"""Analytic grasp metrics: contact-force QP residual, Q1 (epsilon) quality, contact count, penetration.

All functions take contacts as arrays: ``points (..., k, 3)`` on the object surface and
``normals (..., k, 3)`` pointing **from the hand into the object** (the direction in which a finger
pushes). Points are relative to the object's reference point ``centre`` (default: origin, the
object frame's origin / CoM — where the validation pushes are applied). Contacts can be padded:
``mask (..., k)`` marks the real ones.

Contact model. Each contact carries a normal force ``a_n``, tangential force ``f_t`` with Coulomb
friction ``|f_t| <= mu a_n`` and, optionally (soft finger, MuJoCo condim 4), a torsional moment
``|tau| <= torsional a_n`` about the normal (units of length, like MuJoCo's torsional friction).
Torques are divided by ``length_scale`` (default: the largest contact distance from ``centre``)
so forces and torques are commensurate and the metrics are invariant to object scale.

QP residual — which form and why. ``qp_residual`` solves, for each of the six unit pushes
``w_k`` = +-x, +-y, +-z (pure force at the centre, exactly the six-direction validation test),

    r_k = min_f || G f + w_k ||   s.t. every contact force inside its friction cone,

and returns ``max_k r_k`` in [0, 1] (a unit push that no contact force can touch gives 1). It is
0 exactly when the contacts can cancel every one of the validation's pushes, needs no force
normalisation, and is scale-free. The BODex/Dexonomy-style balanced form ``min ||G f||`` with a
normal-force floor answers a different question (do the contacts squeeze the object in
equilibrium?) and yields the internal forces a squeeze needs; it is ``balanced_contact_forces``,
used to derive ``squeeze_q``. Both are solved with batched projected-gradient (FISTA) in JAX: the
cone projection is closed form, the problems are tiny (k <= ~20 contacts) and there is no batched
second-order-cone QP solver in our stack (qpsolvers/clarabel are per-problem, CPU only), so a
fixed-iteration first-order solver that jit/vmaps over 10^5 grasps is the right tool.

Q1 (Ferrari–Canny epsilon): friction cones linearised to 8 edges (plus +-torsional moment per
edge when ``torsional > 0``), unit normal force per contact; Q1 = radius of the largest ball at
the origin inside the convex hull of the primitive wrenches, 0 when the origin is not strictly
inside. Computed per grasp with scipy's Qhull on the CPU, grasps spread over a thread pool.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from functools import lru_cache, partial
from typing import Callable

import jax
import jax.numpy as jnp
import numpy as np
from scipy.spatial import ConvexHull, QhullError

from dexfactory.protocol import PhysicsOptions

#: Default sliding friction of the metrics: the protocol's.
PROTOCOL_MU = PhysicsOptions().friction[0]

SIX_PUSHES = np.array(
    [[1, 0, 0, 0, 0, 0], [-1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, -1, 0, 0, 0, 0],
     [0, 0, 1, 0, 0, 0], [0, 0, -1, 0, 0, 0]],
    dtype=np.float64,
)


def _tangent_basis(n):
    """Two unit tangents orthogonal to unit normals ``n (..., 3)`` (any consistent choice)."""
    helper = jnp.where(jnp.abs(n[..., :1]) < 0.9, jnp.array([1.0, 0.0, 0.0]), jnp.array([0.0, 1.0, 0.0]))
    t1 = jnp.cross(n, helper)
    t1 = t1 / jnp.linalg.norm(t1, axis=-1, keepdims=True)
    t2 = jnp.cross(n, t1)
    return t1, t2


def _length_scale(points, mask, length_scale):
    if length_scale is not None:
        return jnp.asarray(length_scale, dtype=points.dtype)
    r = jnp.linalg.norm(points, axis=-1) * mask
    return jnp.maximum(jnp.max(r), 1e-6)


def _cone_generators(points, normals, mask, mu, torsional, length_scale):
    """Per-contact wrench columns in cone-scaled coordinates.

    Returns ``B (k, 6, m)`` with m = 3 (point contact) or 4 (soft finger): column 0 is the
    normal-force wrench, the others are ``mu``/``torsional``-scaled tangential/torsional
    wrenches, so the friction cone becomes the standard second-order cone
    ``||x[1:]|| <= x[0]`` in these coordinates. Padded contacts get zero columns.
    """
    n = normals / jnp.linalg.norm(normals, axis=-1, keepdims=True)
    t1, t2 = _tangent_basis(n)
    L = _length_scale(points, mask, length_scale)

    def wrench(force):
        return jnp.concatenate([force, jnp.cross(points, force) / L], axis=-1)

    cols = [wrench(n), mu * wrench(t1), mu * wrench(t2)]
    if torsional is not None:
        cols.append(jnp.concatenate([jnp.zeros_like(n), torsional * n / L], axis=-1))
    B = jnp.stack(cols, axis=-1)  # (k, 6, m)
    return B * mask[:, None, None]


def _project_floored_cone(x, floor):
    """Euclidean projection of each row of ``x (k, m)`` onto {||x[1:]|| <= x[0], x[0] >= floor}.

    Closed form: reduce to the 2-D point (a, b) = (x[0], ||x[1:]||) and project onto the
    polygon {b <= a, a >= floor}; the tangential direction is kept.
    """
    a = x[:, 0]
    v = x[:, 1:]
    b = jnp.linalg.norm(v, axis=-1)
    inside = (b <= a) & (a >= floor)
    t = jnp.maximum((a + b) / 2.0, floor)  # onto the ray b = a, a >= floor
    ray = (t, t)
    edge = (jnp.full_like(a, floor), jnp.clip(b, 0.0, floor))  # onto the segment a = floor
    d_ray = (a - ray[0]) ** 2 + (b - ray[1]) ** 2
    d_edge = (a - edge[0]) ** 2 + (b - edge[1]) ** 2
    use_ray = d_ray <= d_edge
    a_new = jnp.where(inside, a, jnp.where(use_ray, ray[0], edge[0]))
    b_new = jnp.where(inside, b, jnp.where(use_ray, ray[1], edge[1]))
    scale = jnp.where(b > 1e-12, b_new / jnp.maximum(b, 1e-12), 0.0)
    return jnp.concatenate([a_new[:, None], v * scale[:, None]], axis=-1)


def _fista(B, target, floor, mask, iters):
    """min_x 0.5 ||sum_i B_i x_i + target||^2 over floored cones, by FISTA. Returns x (k, m)."""
    k, _, m = B.shape
    G = B.transpose(1, 0, 2).reshape(6, k * m)
    lip = jnp.maximum(jnp.linalg.eigvalsh(G @ G.T)[-1], 1e-12)
    step = 1.0 / lip
    floor_k = floor * mask  # padded contacts may sit at 0

    def project(x):
        return _project_floored_cone(x, floor_k) * mask[:, None]

    def body(_, carry):
        x, y, tk = carry
        r = G @ y.reshape(-1) + target
        grad = (G.T @ r).reshape(k, m)
        x_new = project(y - step * grad)
        t_new = (1.0 + jnp.sqrt(1.0 + 4.0 * tk * tk)) / 2.0
        y_new = x_new + ((tk - 1.0) / t_new) * (x_new - x)
        return x_new, y_new, t_new

    x0 = project(jnp.zeros((k, m), dtype=B.dtype))
    x, _, _ = jax.lax.fori_loop(0, iters, body, (x0, x0, jnp.asarray(1.0, dtype=B.dtype)))
    return x, G


def _to_forces(x, points, normals, mu, torsional):
    """Cone coordinates -> contact forces (k, 3) and torsional moments (k,)."""
    n = normals / jnp.linalg.norm(normals, axis=-1, keepdims=True)
    t1, t2 = _tangent_basis(n)
    force = x[:, :1] * n + mu * (x[:, 1:2] * t1 + x[:, 2:3] * t2)
    moment = torsional * x[:, 3] if x.shape[1] == 4 else jnp.zeros(x.shape[0], dtype=x.dtype)
    return force, moment


def _prep(points, normals, mask, centre):
    # Host-side float32 (numpy): eager jnp ops here compiled one program per op and shape.
    points = np.asarray(points, dtype=np.float32)
    normals = np.asarray(normals, dtype=np.float32)
    mask = np.ones(points.shape[:-1], dtype=np.float32) if mask is None else np.asarray(mask, dtype=np.float32)
    if centre is not None:
        points = points - np.asarray(centre, dtype=np.float32)[..., None, :]
    return points, normals, mask


@jax.jit
def _spread(p, msk):
    """Per-grasp length scale by default: the farthest real contact from the centre."""
    return jnp.maximum(jnp.max(jnp.linalg.norm(p, axis=-1) * msk, axis=-1), 1e-6)


@partial(jax.jit, static_argnames=("soft", "iters"))
def _qp_residual_batch(points, normals, mask, mu, torsional, length_scale, pushes, soft, iters):
    def one(p, n, msk, ls):
        B = _cone_generators(p, n, msk, mu, torsional if soft else None, ls)

        def per_push(w):
            x, G = _fista(B, w, 0.0, msk, iters)
            return jnp.linalg.norm(G @ x.reshape(-1) + w)

        return jax.vmap(per_push)(pushes)

    return jax.vmap(one)(points, normals, mask, length_scale)


def _flat_batch(points, normals, mask, centre, length_scale):
    """Grasps over any leading axes as one flat batch: (batch shape, k, points, normals, mask,
    per-grasp length scale, by default the farthest contact from the centre)."""
    points, normals, mask = _prep(points, normals, mask, centre)
    batch_shape = points.shape[:-2]
    k = points.shape[-2]
    p = points.reshape(-1, k, 3)
    msk = mask.reshape(-1, k)
    if length_scale is None:
        ls = _spread(p, msk)
    else:
        ls = np.broadcast_to(np.asarray(length_scale, dtype=p.dtype), batch_shape).reshape(-1)
    return batch_shape, k, p, normals.reshape(-1, k, 3), msk, ls


def qp_residual(points, normals, *, mu=PROTOCOL_MU, torsional=0.0, mask=None, centre=None,
                length_scale=None, pushes=SIX_PUSHES, iters=400, per_push=False):
    """Worst-case friction-cone QP residual against unit pushes; batched over leading axes.

    ``points, normals (..., k, 3)``; returns ``(...)`` float (``(..., 6)`` with ``per_push``).
    0 = every push in ``pushes`` (default the six validation directions) can be cancelled by
    contact forces inside the friction cones; 1 = some push is untouched by any contact force.

    Args:
      points: (..., k, 3) contact points.
      normals: (..., k, 3) unit normals into the object.
      mu: sliding friction (default the protocol's).
      torsional: torsional friction, m (0: none).
      mask: (..., k) real contacts.
      centre: (..., 3) where the pushes act (default the contacts' centroid).
      length_scale: m turning torques into forces (default from the contacts' spread).
      pushes: (P, 6) unit wrenches.
      iters: FISTA iterations.
      per_push: return each push's residual.

    Returns:
      (...) worst residuals in [0, 1], or (..., P) with ``per_push``.
    """
    batch_shape, k, p, n, msk, ls = _flat_batch(points, normals, mask, centre, length_scale)
    res = _qp_residual_batch(p, n, msk, np.float32(mu), np.float32(torsional), ls,
                             np.asarray(pushes, dtype=p.dtype), torsional > 0, iters)
    res = np.asarray(res).reshape(*batch_shape, -1)
    return res if per_push else res.max(axis=-1)


@partial(jax.jit, static_argnames=("soft", "iters"))
def _balanced_batch(points, normals, mask, mu, torsional, floor, length_scale, soft, iters):
    def one(p, n, msk, ls):
        B = _cone_generators(p, n, msk, mu, torsional if soft else None, ls)
        x, G = _fista(B, jnp.zeros(6, dtype=p.dtype), floor, msk, iters)
        force, moment = _to_forces(x, p, n, mu, torsional)
        resid = jnp.linalg.norm(G @ x.reshape(-1)) / jnp.maximum(jnp.sum(x[:, 0] * msk), 1e-12)
        return force * msk[:, None], moment * msk, resid

    return jax.vmap(one)(points, normals, mask, length_scale)


def balanced_contact_forces(points, normals, *, mu=PROTOCOL_MU, torsional=0.0, normal_floor=1.0, mask=None,
                            centre=None, length_scale=None, iters=400):
    """BODex-style squeeze forces: min ||G f|| with every normal force >= ``normal_floor``.

    Returns ``(forces (..., k, 3), moments (..., k), residual (...))`` where forces are what the
    hand applies to the object at each contact (hand frame = the frame of ``points``) and the
    residual is ``||G f|| / sum f_n`` (0 = the contacts squeeze the object in equilibrium). Use
    the forces for ``squeeze_q = q + K^-1 J^T f``.

    Args:
      points: (..., k, 3) contact points.
      normals: (..., k, 3) unit normals into the object.
      mu: sliding friction (default the protocol's).
      torsional: torsional friction, m.
      normal_floor: N, the least normal force per contact.
      mask: (..., k) real contacts.
      centre: (..., 3) torque reference point.
      length_scale: m turning torques into forces.
      iters: FISTA iterations.

    Returns:
      ``(forces (..., k, 3), moments (..., k), residual (...))``.
    """
    batch_shape, k, p, n, msk, ls = _flat_batch(points, normals, mask, centre, length_scale)
    f, m, r = _balanced_batch(p, n, msk, np.float32(mu), np.float32(torsional),
                              np.float32(normal_floor), ls, torsional > 0, iters)
    return (np.asarray(f).reshape(*batch_shape, k, 3), np.asarray(m).reshape(*batch_shape, k),
            np.asarray(r).reshape(batch_shape))


def primitive_wrenches(points, normals, *, mu, torsional=0.0, n_edges=8, length_scale=None):
    """Linearised-cone primitive wrenches (k * n_edges [* 2], 6) for one grasp (numpy).

    Args:
      points: (k, 3) contact points.
      normals: (k, 3) unit normals into the object.
      mu: sliding friction.
      torsional: torsional friction, m (adds the two spin wrenches per edge).
      n_edges: edges of the linearised cone.
      length_scale: m turning torques into forces.

    Returns:
      (k * n_edges [* 2], 6) wrenches.
    """
    points = np.asarray(points, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    helper = np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    t2 = np.cross(n, t1)
    L = length_scale if length_scale is not None else max(np.linalg.norm(points, axis=-1).max(), 1e-6)
    ang = 2 * np.pi * np.arange(n_edges) / n_edges
    edges = n[:, None, :] + mu * (np.cos(ang)[None, :, None] * t1[:, None, :]
                                   + np.sin(ang)[None, :, None] * t2[:, None, :])  # (k, E, 3)
    torque = np.cross(points[:, None, :], edges) / L
    w = np.concatenate([edges, torque], axis=-1)  # (k, E, 6)
    if torsional > 0:
        twist = np.concatenate([np.zeros_like(n), torsional * n / L], axis=-1)[:, None, :]
        w = np.concatenate([w + twist, w - twist], axis=1)
    return w.reshape(-1, 6)


def q1_epsilon(points, normals, *, mu=PROTOCOL_MU, torsional=0.0, mask=None, centre=None, n_edges=8,
               length_scale=None):
    """Ferrari–Canny Q1 for a batch of grasps ``(..., k, 3)``; returns ``(...)`` float >= 0.

    Args:
      points: (..., k, 3) contact points.
      normals: (..., k, 3) unit normals into the object.
      mu: sliding friction (default the protocol's).
      torsional: torsional friction, m.
      mask: (..., k) real contacts.
      centre: (..., 3) torque reference point.
      n_edges: edges of the linearised cone.
      length_scale: m turning torques into forces.

    Returns:
      (...) Q1 values (0 where the wrench hull misses the origin).
    """
    return q1_epsilon_later(points, normals, mu=mu, torsional=torsional, mask=mask, centre=centre,
                            n_edges=n_edges, length_scale=length_scale)()


def q1_epsilon_later(points, normals, *, mu=PROTOCOL_MU, torsional=0.0, mask=None, centre=None, n_edges=8,
                     length_scale=None) -> Callable[[], np.ndarray]:
    """``q1_epsilon`` started on the hull threads; call the result for the values.

    A GPU job's main thread spent a tenth of its time waiting on these hulls between stage 2
    and validation; started early, they run while it waits on the GPU instead.

    Args:
      points, normals, mu, torsional, mask, centre, n_edges, length_scale: as :func:`q1_epsilon`.

    Returns:
      A function returning :func:`q1_epsilon`'s values (blocks until done).
    """
    points = np.asarray(points, dtype=np.float64)
    normals = np.asarray(normals, dtype=np.float64)
    if centre is not None:
        points = points - np.asarray(centre, dtype=np.float64)[..., None, :]
    batch_shape = points.shape[:-2]
    k = points.shape[-2]
    p = points.reshape(-1, k, 3)
    n = normals.reshape(-1, k, 3)
    msk = np.ones(p.shape[:2], bool) if mask is None else np.asarray(mask, bool).reshape(-1, k)

    def one(i):
        if msk[i].sum() == 0:
            return 0.0
        w = primitive_wrenches(p[i][msk[i]], n[i][msk[i]], mu=mu, torsional=torsional,
                               n_edges=n_edges, length_scale=length_scale)
        return _q1_of_wrenches(w)

    # A 6-D hull of a grasp's ~100-400 primitive wrenches costs qhull 20-100 ms; scipy releases
    # the GIL inside qhull, so threads scale with the cores (16 on a GPU host).
    futures = [_hull_pool().submit(one, i) for i in range(p.shape[0])]
    return lambda: np.array([f.result() for f in futures], dtype=float).reshape(batch_shape)


@lru_cache(maxsize=1)
def _hull_pool() -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=len(os.sched_getaffinity(0)), thread_name_prefix="q1-hull")


def _q1_of_wrenches(w):
    """Largest origin-centred ball inside conv(w); 0 if the origin is not strictly inside."""
    if w.shape[0] <= 6 or np.linalg.matrix_rank(w - w.mean(axis=0), tol=1e-9) < 6:
        return 0.0
    try:
        hull = ConvexHull(w)
    except QhullError:  # flat (lower-dimensional) hull: origin cannot be interior
        return 0.0
    # Facet equations: normal . x + offset <= 0 inside, unit normals -> origin distance = -offset.
    dist = -hull.equations[:, -1]
    return float(max(dist.min(), 0.0))


def contact_count(body_distances, threshold=2e-3):
    """Number of hand bodies within ``threshold`` of the object: ``(..., nbody) -> (...)`` int.

    Args:
      body_distances: (..., nbody) signed distances, m.
      threshold: m.

    Returns:
      (...) int counts.
    """
    return (np.asarray(body_distances) <= threshold).sum(axis=-1)


def finger_contact_bits(body_distances, groups, threshold=2e-3):
    """Bitmask per grasp: bit g set when any body of ``groups[g]`` (index lists) is in contact.

    Args:
      body_distances: (..., nbody) signed distances, m.
      groups: body index lists, one per group.
      threshold: m.

    Returns:
      (...) int64 bitmasks.
    """
    d = np.asarray(body_distances)
    bits = np.zeros(d.shape[:-1], dtype=np.int64)
    for g, idx in enumerate(groups):
        touching = (d[..., list(idx)] <= threshold).any(axis=-1)
        bits |= touching.astype(np.int64) << g
    return bits


def max_penetration(signed_distances):
    """Deepest penetration (m, >= 0) from signed distances ``(..., n)`` (negative = inside).

    Args:
      signed_distances: (..., n) distances, m.

    Returns:
      (...) depths, m.
    """
    d = np.asarray(signed_distances)
    return np.maximum(-d.min(axis=-1), 0.0)
