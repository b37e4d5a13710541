"""Stage 1 — global object alignment (JAX + optax), batched over (template x object x seed).

The hand stays fixed in the template pose (hand root frame = the frame of the template's
contacts); the *object* pose and scale are optimised so every template contact lies on the
object surface with the object's outward normal opposite to the template normal (template
normals point from the hand into the object). Method after Dexonomy's ``init`` stage.

Per candidate the parameters are a rotation vector ``w`` (R = exp(w) R0), a translation offset
and a scale logit (s = lo + (hi - lo) sigmoid(u), so the scale never leaves ``scale_range``).
The object maps into the hand frame as ``x_hand = R (s x_obj) + t``. Loss, minimised with optax
L-BFGS (zoom line search; Adam is an option) for ``steps`` iterations:

    contact_weight * mean_j d_j^2 + normal_weight * mean_j ||R g_j + n_j||^2
      + penetration_weight * mean_h relu(-d_h)^2

with ``d_j`` the signed distance of contact j to the scaled object, ``g_j`` the object's outward
normal (SDF gradient) there, and ``d_h`` the signed distance of hand collider sample points. The
signed distance is the geometry kernel's JAX twin (:func:`dexfactory.scene.geometry.object_sdf_jax`:
sphere / box / capsule analytic, convex mesh = max over face planes), differentiated for normals.

Why L-BFGS and not Dexonomy's Adam: the loss is a small smooth least-squares problem, which
L-BFGS drives far below the rejection threshold in a few iterations (figures: the Tuning notes
of ``docs/architecture.md``).

Seeds: object surface points (outward normal n_p) x ``in_plane_rotations`` angles about the
template's approach axis ``a`` (palm +z): R0 turns n_p onto -a (that surface faces the palm), then
spins about ``a``; t0 puts the object's bounding-box centre on the template's grasp centre (the
point nearest to all contact normal lines: a wrap's axis, a sphere grasp's centre).

Passes: (template, object) pairs whose contacts span more than the object's bounding-box
diagonal are skipped (:func:`compatible_pairs`); the first pass runs ``n_seeds`` per pair; a
retry pass (``retry_seeds``) re-seeds the closest pairs of templates that found nothing; a
near-miss pass (``near_miss_seeds``) seeds around the closest poses of those still without one; a
resampling pass (``resample_seeds``) seeds around accepted poses (of each template's
``resample_pairs`` best pairs, taken round-robin over object categories with
``resample_by_category``: :func:`resample_pair_choice`).

Rejection (``AlignConfig``): max contact error > 1 mm, max normal error ``||n_obj + n_hand||``
> 0.3, hand penetration (collider sample points inside the object) > ``max_penetration``, and the
friction-cone QP residual of the aligned contacts (``metrics.qp_residual``, the six validation
pushes) > ``max_qp_residual``. Survivors are thinned per (template, object) by farthest-point
sampling in pose space (translation / object size, rotation matrix, scale).

API (for stage 2)::

    res = align(hand, templates, objects, n_seeds=64, seed=0, scale_range=(0.8, 1.2))
    res.template_index, res.object_index, res.object_id       # (N,) per candidate
    res.object_pos, res.object_quat, res.object_scale         # object pose in the hand root frame
    res.contact_error, res.normal_error, res.penetration, res.qp_residual   # (N,)
    res.accepted                                              # passed every filter
    res.selected                                              # accepted and kept by FPS
    kept = res.subset(res.selected)
    root_pos, root_quat = kept.root_pose_in_object()          # what grasp records store
    kept.contact_points_object()                              # (N, K, 3) contacts on the object

``root_pose_in_object`` inverts the object pose: the hand root pose in the (scaled) object frame,
which is how grasps are stored. ``object_*`` are what a scene with a fixed hand at the origin
needs. Candidates are processed in fixed-size chunks (``AlignConfig.batch_size``) so one
compilation serves every call with the same template/object padding.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields
from functools import partial
from typing import Literal

import jax
import jax.numpy as jnp
import numpy as np

import optax
import pydantic

from dexfactory.batching import fixed_batches, to_device
from dexfactory.errors import ConfigError
from dexfactory.protocol import ValidationProtocol
from dexfactory.scene.frames import axis_angle, invert_pose, mat_to_quat, quat_to_mat, rotation_between, rotvec_to_mat_jax
from dexfactory.scene.geometry import PaddedObjects, object_sdf_jax, sdf_and_normal_jax
from dexfactory.validate import metrics


class AlignConfig(pydantic.BaseModel):
    """Stage-1 optimiser settings and rejection thresholds (defaults after Dexonomy ``init``)."""

    model_config = pydantic.ConfigDict(extra="forbid")
    optimizer: Literal["lbfgs", "adam"] = pydantic.Field(
        "lbfgs", description="optax L-BFGS (zoom line search) or Adam with cosine-decayed rate")
    steps: int = pydantic.Field(40, ge=1, description="optimiser iterations")
    learning_rate: float = pydantic.Field(2e-2, gt=0, description="peak Adam learning rate (Adam only)")
    translation_unit: float = pydantic.Field(0.05, gt=0, description="m per unit of the translation parameter")
    contact_weight: float = pydantic.Field(1e4, ge=0, description="weight of mean squared contact distance (m^2)")
    normal_weight: float = pydantic.Field(1.0, ge=0, description="weight of mean squared normal mismatch")
    penetration_weight: float = pydantic.Field(1e4, ge=0, description="weight of mean squared hand penetration (m^2)")
    loss_collider_points: int = pydantic.Field(96, ge=1, description="hand collider samples in the loss (all are checked)")
    in_plane_rotations: int = pydantic.Field(8, ge=1, description="seed rotations about the approach axis per surface point")
    max_contact_error: float = pydantic.Field(1e-3, gt=0, description="m, worst contact's distance to the surface")
    max_normal_error: float = pydantic.Field(0.3, gt=0, description="worst ||n_obj + n_hand|| (0 = opposite normals)")
    max_penetration: float = pydantic.Field(3e-3, ge=0, description="m, deepest hand collider sample inside the object")
    max_qp_residual: float = pydantic.Field(0.05, gt=0, description="six-push friction-cone QP residual threshold")
    qp_iters: int = pydantic.Field(200, ge=1, description="FISTA iterations of the stage-1 QP")
    keep_per_pair: int = pydantic.Field(16, ge=1, description="FPS survivors per (template, object)")
    resample_seeds: int = pydantic.Field(0, ge=0, description="second pass: seeds per (template, object) that had an accepted pose, drawn around its accepted poses")
    retry_seeds: int = pydantic.Field(0, ge=0, description="first pass again with this many new seeds per pair, for templates none of whose pairs aligned")
    retry_pairs: int = pydantic.Field(4, ge=1, description="retry: each such template's pairs with the smallest first-pass contact error")
    near_miss_seeds: int = pydantic.Field(0, ge=0, description="after the retry, for templates still without an accepted pose: this many seeds drawn around their closest poses")
    near_miss_score: float = pydantic.Field(1.5, gt=1, description="a closest pose counts when its worst error over threshold ratio is below this")
    resample_pairs: int = pydantic.Field(0, ge=0, description="second pass: at most this many pairs per template, those with the most accepted first-pass poses (0 = every pair with one)")
    resample_by_category: bool = pydantic.Field(
        True, description="with resample_pairs: a template's resampled pairs go round-robin over object categories "
        "(the best pair of each category, then the second best, ...), so the candidates of one type are not all on "
        "one category's objects (off: the best pairs overall, ties to the lowest object index)")
    resample_rotation_deg: float = pydantic.Field(20.0, ge=0, description="second pass: std of the seed rotation noise")
    resample_translation: float = pydantic.Field(0.005, ge=0, description="m, second pass: std of the seed translation noise")
    rotation_weight: float = pydantic.Field(0.5, ge=0, description="FPS pose metric: weight of rotation-matrix distance")
    # One compile per shape bucket: the passes after the first (retry, near miss, resampling)
    # call with odd sizes, each a compile of its own (figures: docs/architecture.md, tuning notes).
    batch_size: int = pydantic.Field(128, ge=1, description="candidates per compiled chunk")
    pad_batches: bool = pydantic.Field(
        True, description="pad every call to batch_size: one compile per shape bucket (off: a call "
        "shorter than batch_size rounds up to a power of two up to 64, then to a multiple of 64)")


@dataclass(frozen=True)
class TemplateArrays:
    """Padded template data for JAX: T templates, K contacts, H hand collider sample points."""

    contacts: np.ndarray         # (T, K, 3) hand frame
    normals: np.ndarray          # (T, K, 3) unit, from the hand into the object
    mask: np.ndarray             # (T, K) bool
    collider_points: np.ndarray  # (T, H, 3) hand collider surface samples at the template q
    approach: np.ndarray         # (T, 3) unit, from the palm towards the object


# ------------------------------------------------------------------------------------------
# The optimisation
# ------------------------------------------------------------------------------------------


def _pose(params, R0, t0, lo, hi, unit):
    R = rotvec_to_mat_jax(params["w"]) @ R0
    t = t0 + unit * params["t"]
    s = lo + (hi - lo) * jax.nn.sigmoid(params["u"])
    return R, t, s


def _terms(params, R0, t0, lo, hi, tpl, obj, unit, points_key="loss_points"):
    """Per-contact distances (K,), normal mismatches (K,), collider distances (H,)."""
    R, t, s = _pose(params, R0, t0, lo, hi, unit)

    def contact(c):
        x = R.T @ (c - t) / s
        d, g = sdf_and_normal_jax(obj, x)
        return d * s, R @ g

    d, g_hand = jax.vmap(contact)(tpl["contacts"])
    n_err2 = jnp.sum(jnp.square(g_hand + tpl["normals"]), axis=-1)  # squared: finite gradient at 0
    d_h = jax.vmap(lambda h: object_sdf_jax(obj, R.T @ (h - t) / s) * s)(tpl[points_key])
    return d, n_err2, d_h, g_hand


def _loss(params, R0, t0, lo, hi, tpl, obj, cfg):
    d, n_err2, d_h, _ = _terms(params, R0, t0, lo, hi, tpl, obj, cfg["unit"])
    m = tpl["mask"]
    msum = jnp.maximum(jnp.sum(m), 1.0)
    contact = jnp.sum(m * d * d) / msum
    normal = jnp.sum(m * n_err2) / msum
    pen = jnp.mean(jnp.square(jnp.maximum(-d_h, 0.0)))
    return cfg["wc"] * contact + cfg["wn"] * normal + cfg["wp"] * pen


def _make_optimizer(kind: str, steps: int, lr):
    if kind == "lbfgs":
        # Fewer line-search steps than optax's default 20: under vmap the zoom loop runs until
        # the slowest candidate finishes, and these small least-squares losses rarely need more.
        return optax.lbfgs(linesearch=optax.scale_by_zoom_linesearch(max_linesearch_steps=8,
                                                                     initial_guess_strategy="one"))
    return optax.adam(optax.cosine_decay_schedule(lr, steps, alpha=0.02))


@partial(jax.jit, static_argnames=("steps", "optimizer"))
def _optimise_chunk(R0, t0, lo, hi, tidx, oidx, tpls, objs, cfg, steps, optimizer):
    """Optimise a chunk of candidates; returns final pose and per-candidate diagnostics."""

    def gather(tree, i):
        return jax.tree.map(lambda a: a[i], tree)

    def run_one(R0_, t0_, lo_, hi_, ti, oi):
        tpl = gather(tpls, ti)
        obj = gather(objs, oi)
        opt = _make_optimizer(optimizer, steps, cfg["lr"])
        params = {"w": jnp.zeros(3), "t": jnp.zeros(3), "u": jnp.zeros(())}
        state = opt.init(params)

        def f(p):
            return _loss(p, R0_, t0_, lo_, hi_, tpl, obj, cfg)

        if optimizer == "lbfgs":  # reuses the line search's last evaluation
            value_and_grad = optax.value_and_grad_from_state(f)
        else:
            plain = jax.value_and_grad(f)

            def value_and_grad(p, state):
                del state
                return plain(p)

        def step(carry, _):
            p, st, best_p, best_v = carry
            v, g = value_and_grad(p, state=st)
            # keep the best finite iterate: L-BFGS can produce NaN once the gradient vanishes
            better = jnp.isfinite(v) & (v < best_v)
            best_p = jax.tree.map(lambda a, b: jnp.where(better, a, b), p, best_p)
            best_v = jnp.where(better, v, best_v)
            upd, st = opt.update(g, st, p, value=v, grad=g, value_fn=f)
            return (optax.apply_updates(p, upd), st, best_p, best_v), None

        init = (params, state, params, jnp.asarray(jnp.inf, jnp.float32))
        (last, _, best, best_v), _ = jax.lax.scan(step, init, None, length=steps)
        v_last = f(last)
        use_last = jnp.isfinite(v_last) & (v_last < best_v)
        params = jax.tree.map(lambda a, b: jnp.where(use_last, a, b), last, best)
        R, t, s = _pose(params, R0_, t0_, lo_, hi_, cfg["unit"])
        d, n_err2, d_h, g_hand = _terms(params, R0_, t0_, lo_, hi_, tpl, obj, cfg["unit"], "collider_points")
        n_err = jnp.sqrt(n_err2)
        m = tpl["mask"]
        c_err = jnp.max(jnp.where(m, jnp.abs(d), 0.0))
        nrm_err = jnp.max(jnp.where(m, n_err, 0.0))
        pen = jnp.maximum(-jnp.min(d_h), 0.0)
        surface = tpl["contacts"] - d[:, None] * g_hand  # closest object points, hand frame
        return R, t, s, c_err, nrm_err, pen, surface, -g_hand

    return jax.vmap(run_one)(R0, t0, lo, hi, tidx, oidx)


@dataclass
class AlignResult:
    """Stage-1 candidates (numpy, one row each); see the module docstring."""

    template_index: np.ndarray   # (N,) int, index into the templates passed to align()
    object_index: np.ndarray     # (N,) int, index into the objects passed to align()
    object_id: np.ndarray        # (N,) str
    object_pos: np.ndarray       # (N, 3) object origin in the hand root frame
    object_quat: np.ndarray      # (N, 4) wxyz, object frame -> hand root frame
    object_scale: np.ndarray     # (N,)
    contact_error: np.ndarray    # (N,) m, worst template contact's distance to the surface
    normal_error: np.ndarray     # (N,) worst ||n_obj + n_hand||
    penetration: np.ndarray      # (N,) m, deepest hand collider sample inside the object
    qp_residual: np.ndarray      # (N,) six-push friction-cone residual of the aligned contacts
    accepted: np.ndarray         # (N,) bool, passed every threshold
    selected: np.ndarray         # (N,) bool, accepted and kept by farthest-point sampling
    surface_points: np.ndarray   # (N, K, 3) closest object points to the contacts, hand frame
    surface_normals: np.ndarray  # (N, K, 3) inward object normals there, hand frame
    contact_mask: np.ndarray     # (N, K) bool, real (non-padding) contacts

    def __len__(self) -> int:
        return len(self.template_index)

    def subset(self, mask_or_index) -> "AlignResult":
        """Rows picked by a boolean mask or an index array."""
        return AlignResult(**{f.name: getattr(self, f.name)[mask_or_index] for f in fields(self)})

    def root_pose_in_object(self) -> tuple[np.ndarray, np.ndarray]:
        """Hand root pose in the (scaled) object frame: ``(root_pos (N, 3), root_quat (N, 4))``."""
        return invert_pose(self.object_pos, self.object_quat)

    def contact_points_object(self) -> np.ndarray:
        """Surface points of the contacts in the (scaled) object frame, (N, K, 3)."""
        R = quat_to_mat(self.object_quat)
        return np.einsum("nji,nkj->nki", R, self.surface_points - self.object_pos[:, None, :])


# Stage-1 seeds of one (template, object) often converge to one pose (a symmetric object, a
# narrow basin): poses closer than this in pose_features units (~50 um at a 5 cm object, ~0.1 deg)
# are one grasp, and keeping both would write the same grasp twice.
MIN_POSE_SEPARATION = 1e-3


def farthest_point_indices(features: np.ndarray, k: int, start: int = 0,
                           min_distance: float = MIN_POSE_SEPARATION) -> np.ndarray:
    """Greedy farthest-point sampling: indices of up to ``k`` mutually far rows of ``features``.

    Args:
      features: (N, D) points.
      k: the most indices returned.
      start: the first index chosen.
      min_distance: stop once every remaining row is within this distance of a chosen one (so
        coincident rows are never chosen twice, even when ``k >= N``).

    Returns:
      The chosen indices, in the order chosen.
    """
    n = len(features)
    if n == 0:
        return np.zeros(0, dtype=int)
    chosen = [start]
    dist = np.linalg.norm(features - features[start], axis=1)
    while len(chosen) < min(k, n):
        nxt = int(np.argmax(dist))
        if dist[nxt] <= min_distance:
            break
        chosen.append(nxt)
        dist = np.minimum(dist, np.linalg.norm(features - features[nxt], axis=1))
    return np.asarray(chosen)


def pose_features(pos, quat, scale, size, rotation_weight=0.5) -> np.ndarray:
    """Pose-space embedding for FPS: [pos / size, w * R (flattened), scale]."""
    R = quat_to_mat(quat).reshape(len(pos), 9)
    return np.concatenate([pos / np.asarray(size)[:, None], rotation_weight * R,
                           np.asarray(scale)[:, None]], axis=1)


def grasp_centre(points: np.ndarray, normals: np.ndarray, reg: float = 0.05) -> np.ndarray:
    """The point nearest to all contact normal lines (regularised toward the contact centroid).

    For a wrap it lies on the cylinder axis, for a sphere grasp at the sphere centre, for a pinch
    on the pinch line: where an object's centre should start.
    """
    n = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    P = np.eye(3)[None] - n[:, :, None] * n[:, None, :]          # projectors off each normal
    A = P.sum(axis=0) + reg * len(points) * np.eye(3)
    b = np.einsum("kij,kj->i", P, points) + reg * len(points) * points.mean(axis=0)
    return np.linalg.solve(A, b)


PairRng = Callable[[int, int], np.random.Generator]  # (template index, object index or -1) -> generator


def pair_generators(seed: int, template_keys: Sequence[str],
                    object_keys: Sequence[str]) -> Callable[[str, int, int], np.random.Generator]:
    """``rng(pass_, template, object)`` → a generator for one pass over one (template, object)
    pair (``object`` -1: the whole template), seeded from the job seed and the pair's *names*.

    One shared stream would make a pair's seeds depend on every pair drawn before it, so adding
    a type to a job changed what stage 1 found for the others (the adducted-thumb template
    aligned in a job of its own and nowhere in the quick start)."""
    def rng(pass_: str, ti: int, oi: int) -> np.random.Generator:
        label = f"{seed}/{pass_}/{template_keys[ti]}/{object_keys[oi] if oi >= 0 else '*'}"
        return np.random.default_rng(int.from_bytes(hashlib.sha256(label.encode()).digest()[:8], "little"))
    return rng


def make_seeds(template_arrays: TemplateArrays, objects: Sequence, pairs: np.ndarray, n_seeds: int,
               rng: PairRng, scale: float, in_plane_rotations: int):
    """Initial rotations R0 (N, 3, 3) and translations t0 (N, 3) for each (template, object) pair.

    Rotation: a random object surface point's outward normal turned onto -approach (that surface
    faces the palm), then one of ``in_plane_rotations`` spins about the approach axis.
    Translation: the object's bounding-box centre on the template's :func:`grasp_centre`.
    ``pairs (M, 2)`` = (template index, object index); ``rng(t, o)`` gives each pair's generator.
    Returns M * n_seeds candidates, pair-major.
    """
    n_rot = min(in_plane_rotations, n_seeds)
    n_pts = -(-n_seeds // n_rot)
    R0s, t0s = [], []
    for ti, oi in pairs:
        gen = rng(int(ti), int(oi))
        pts, nrm = objects[oi].surface_samples(n_pts, gen, scale=1.0)
        a = template_arrays.approach[ti]
        m = template_arrays.mask[ti]
        target = grasp_centre(template_arrays.contacts[ti][m], template_arrays.normals[ti][m])
        R_face = rotation_between(nrm, np.tile(-a, (n_pts, 1)))           # (n_pts, 3, 3)
        angles = 2 * np.pi * (np.arange(n_rot) / n_rot) + gen.uniform(0, 2 * np.pi / n_rot)
        R_spin = axis_angle(np.tile(a, (n_rot, 1)), angles)                 # (n_rot, 3, 3)
        R0 = np.einsum("rij,pjk->prik", R_spin, R_face).reshape(-1, 3, 3)[:n_seeds]
        centre = objects[oi].bounds(1.0).mean(axis=0) * scale
        R0s.append(R0)
        t0s.append(target[None, :] - R0 @ centre)
    return np.concatenate(R0s), np.concatenate(t0s)


def _tree(template_arrays: TemplateArrays, object_arrays: PaddedObjects, loss_points: int = 96):
    H = template_arrays.collider_points.shape[1]
    stride = max(1, -(-H // loss_points))
    tpls = {
        "loss_points": to_device(template_arrays.collider_points[:, ::stride], np.float32),
        "contacts": to_device(template_arrays.contacts, np.float32),
        "normals": to_device(template_arrays.normals, np.float32),
        "mask": to_device(template_arrays.mask),
        "collider_points": to_device(template_arrays.collider_points, np.float32),
    }
    return tpls, object_arrays.jax_tree()


def optimise_candidates(template_arrays: TemplateArrays, object_arrays: PaddedObjects, template_index,
                        object_index, R0, t0, scale_lo, scale_hi, config: AlignConfig = AlignConfig()):
    """Run the stage-1 optimiser on explicit candidates; numpy dict of per-candidate outputs.

    Processes fixed-size chunks of ``config.batch_size`` (the last one padded) so repeated calls
    reuse one compilation.
    """
    n = len(template_index)
    tpls, objs = _tree(template_arrays, object_arrays, config.loss_collider_points)
    cfg = {"lr": np.float32(config.learning_rate), "unit": np.float32(config.translation_unit),
           "wc": np.float32(config.contact_weight), "wn": np.float32(config.normal_weight),
           "wp": np.float32(config.penetration_weight)}
    lo = np.broadcast_to(np.asarray(scale_lo, np.float32), (n,))
    hi = np.broadcast_to(np.asarray(scale_hi, np.float32), (n,))
    # Chunk size: the configured one, every call padded to it (``pad_batches``); unpadded,
    # smaller calls round up (to a power of two up to 64, then to a multiple of 64). The batch
    # size changes the optimiser's float rounding and with it which poses near a threshold
    # align: the same job can align a few poses differently at another size.
    small = max(8, 1 << max(n - 1, 0).bit_length())
    B = config.batch_size if config.pad_batches else min(config.batch_size, small if n <= 64 else -(-n // 64) * 64)
    outs = []
    for pad, keep in fixed_batches(n, B):
        res = _optimise_chunk(
            to_device(R0[pad], np.float32), to_device(t0[pad], np.float32),
            to_device(lo[pad]), to_device(hi[pad]),
            to_device(np.asarray(template_index)[pad]), to_device(np.asarray(object_index)[pad]),
            tpls, objs, cfg, config.steps, config.optimizer)
        outs.append([np.asarray(r)[:keep] for r in res])
    names = ("R", "t", "s", "contact_error", "normal_error", "penetration", "surface_points", "surface_normals")
    return {k: np.concatenate([o[i] for o in outs]) for i, k in enumerate(names)}


def _pow2(n: int) -> int:
    return 1 << max(int(n) - 1, 0).bit_length()


def shape_bucket(obj) -> tuple[int, int]:
    """(parts, planes) padding of an object: one of a few fixed shapes, (1, 1) (single sphere /
    box / capsule), (1, 32), (4, 32) or (4, 2^k >= 128), so a whole object set compiles ~4 times."""
    P, F = len(obj.parts), obj.parts_arrays(1.0)["planes"].shape[1]
    F_b = 1 if F <= 1 else max(32, _pow2(F))
    P_b = 1 if (P == 1 and F_b <= 32) else max(4, _pow2(P))
    return P_b, F_b


def _optimise_by_shape_bucket(template_arrays, objects, tidx, oidx, R0, t0, lo, hi, config):
    """Run :func:`optimise_candidates` once per object shape bucket and reassemble in order.

    Every candidate pays for the padded part/plane count of its batch; grouping objects by
    (parts, planes) keeps spheres and boxes from paying for a 4-part bottle's 128 planes, and the
    fixed bucket shapes keep the number of compilations small.
    """
    buckets: dict[tuple[int, int], list[int]] = {}
    for i, o in enumerate(objects):
        buckets.setdefault(shape_bucket(o), []).append(i)
    out = None
    for (P, F), members in sorted(buckets.items()):
        rows = np.flatnonzero(np.isin(oidx, members))
        if len(rows) == 0:
            continue
        local = {g: k for k, g in enumerate(members)}
        arrays = PaddedObjects.from_objects([objects[i] for i in members], max_parts=P, max_planes=F)
        part = optimise_candidates(template_arrays, arrays, tidx[rows], np.array([local[o] for o in oidx[rows]]),
                                   R0[rows], t0[rows], lo, hi, config)
        if out is None:
            out = {k: np.zeros((len(tidx),) + v.shape[1:], v.dtype) for k, v in part.items()}
        for k, v in part.items():
            out[k][rows] = v
    return out


def _accept(out: dict, mask: np.ndarray, config: AlignConfig, friction: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """The stage-1 filters: contact error, normal error, penetration, friction-cone QP residual
    (``friction`` = the protocol's ``(mu, torsional)``)."""
    centre = out["t"]  # object origin in the hand frame: the validation pushes act there
    mu, torsional = friction
    qp = metrics.qp_residual(out["surface_points"], out["surface_normals"], mu=mu,
                             torsional=torsional, mask=mask, centre=centre, iters=config.qp_iters)
    accepted = ((out["contact_error"] <= config.max_contact_error)
                & (out["normal_error"] <= config.max_normal_error)
                & (out["penetration"] <= config.max_penetration)
                & (qp <= config.max_qp_residual))
    return accepted, qp


def _perturbed_poses(out: dict, pick: np.ndarray, config: AlignConfig, rng: np.random.Generator):
    """Seeds (R0, t0) near the poses ``pick`` of ``out``: each turned about a random axis by a
    normal angle (std ``resample_rotation_deg``) and shifted (std ``resample_translation``)."""
    k = len(pick)
    axis = rng.normal(size=(k, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    angle = np.radians(config.resample_rotation_deg) * rng.normal(size=k)
    R0 = np.einsum("nij,njk->nik", axis_angle(axis, angle), out["R"][pick])
    return R0, out["t"][pick] + rng.normal(scale=config.resample_translation, size=(k, 3))


def resample_pair_choice(counts: dict[tuple[int, int], int], limit: int,
                         categories: Sequence[str] | None = None) -> set[tuple[int, int]]:
    """Which (template, object) pairs the resampling pass seeds when it is capped at ``limit``
    pairs per template: the pairs with the most accepted first-pass poses (ties: the lower
    object index), or, given ``categories``, round-robin over the objects' categories: every
    category's best pair (the categories in the order of those pairs), then every category's
    second best, ... A many-object job resamples only a few pairs per template and its
    resampled poses far outnumber the first pass's, so without the round-robin the few pairs
    that win (with one first-pass seed, the lowest object indices: one family of a generated
    set) hold almost all of a type's candidates.

    Args:
      counts: accepted first-pass poses per (template index, object index).
      limit: pairs per template at most.
      categories: each object's category, by object index; None = rank the pairs overall.

    Returns:
      The chosen pairs.
    """
    keep: set[tuple[int, int]] = set()
    for ti in sorted({t for t, _ in counts}):
        ranked = sorted((p for p in counts if p[0] == ti), key=lambda p: (-counts[p], p[1]))
        if categories is not None:
            by_category: dict[str, list] = {}
            for p in ranked:  # each category's pairs, best first; categories in order of their best
                by_category.setdefault(categories[p[1]], []).append(p)
            queues = list(by_category.values())
            ranked = [q[d] for d in range(max(map(len, queues), default=0)) for q in queues if d < len(q)]
        keep.update(ranked[:limit])
    return keep


def _resample_seeds(out: dict, accepted: np.ndarray, tidx: np.ndarray, oidx: np.ndarray, config: AlignConfig,
                    rng: PairRng, categories: Sequence[str] | None = None):
    """``config.resample_seeds`` new seeds per (template, object) with accepted poses (each
    template's ``config.resample_pairs`` pairs if set, :func:`resample_pair_choice` over
    ``categories`` when ``config.resample_by_category``): an accepted pose turned by a random
    rotation (std ``resample_rotation_deg``) and shifted (std ``resample_translation``)."""
    R0s, t0s, ts, os_ = [], [], [], []
    k = config.resample_seeds
    counts: dict[tuple[int, int], int] = {}
    for key in zip(tidx[accepted].tolist(), oidx[accepted].tolist()):
        counts[key] = counts.get(key, 0) + 1
    if config.resample_pairs:
        # Per template, the pairs that aligned most often: enough candidates for stage 2 at a
        # fraction of the cost of resampling every pair that aligned once.
        keep = resample_pair_choice(counts, config.resample_pairs,
                                    categories if config.resample_by_category else None)
        counts = {p: c for p, c in counts.items() if p in keep}
    for ti, oi in sorted(counts):
        rows = np.flatnonzero(accepted & (tidx == ti) & (oidx == oi))
        gen = rng(ti, oi)
        R0, t0 = _perturbed_poses(out, gen.choice(rows, size=k), config, gen)
        R0s.append(R0)
        t0s.append(t0)
        ts.append(np.full(k, ti))
        os_.append(np.full(k, oi))
    return np.concatenate(R0s), np.concatenate(t0s), np.concatenate(ts), np.concatenate(os_)


def _retry_pairs(out: dict, accepted: np.ndarray, tidx: np.ndarray, oidx: np.ndarray, config: AlignConfig) -> np.ndarray:
    """(template, object) pairs (M, 2) to retry: for every template without an accepted pose,
    its ``config.retry_pairs`` pairs whose best first-pass contact error was smallest."""
    if not config.retry_seeds:
        return np.zeros((0, 2), np.int64)
    out_pairs = []
    for ti in np.unique(tidx):
        if accepted[tidx == ti].any():
            continue
        objs = np.unique(oidx[tidx == ti])
        best = [out["contact_error"][(tidx == ti) & (oidx == o)].min() for o in objs]
        out_pairs.extend((int(ti), int(objs[i])) for i in np.argsort(best)[: config.retry_pairs])
    return np.array(out_pairs, dtype=np.int64).reshape(-1, 2)


def _near_miss_seeds(out: dict, qp: np.ndarray, accepted: np.ndarray, tidx: np.ndarray, oidx: np.ndarray,
                     config: AlignConfig, rng: PairRng):
    """Seeds around the closest poses of templates with no accepted pose: ``near_miss_seeds`` per
    template, each a pose scoring below ``near_miss_score`` (its worst error / threshold ratio;
    1 = on a threshold) turned and shifted as in the resampling pass. Empty when none is close."""
    score = np.maximum.reduce([out["contact_error"] / config.max_contact_error,
                               out["normal_error"] / config.max_normal_error,
                               out["penetration"] / max(config.max_penetration, 1e-9),
                               qp / config.max_qp_residual])
    R0s, t0s, ts, os_ = [], [], [], []
    k = config.near_miss_seeds
    for ti in np.unique(tidx):
        rows = np.flatnonzero(tidx == ti)
        if accepted[rows].any():
            continue
        close = rows[score[rows] < config.near_miss_score]
        if len(close) == 0:
            continue
        close = close[np.argsort(score[close])[:8]]
        gen = rng(int(ti), -1)
        pick = gen.choice(close, size=k)
        R0, t0 = _perturbed_poses(out, pick, config, gen)
        R0s.append(R0)
        t0s.append(t0)
        ts.append(np.full(k, ti))
        os_.append(oidx[pick])
    if not ts:
        return None
    return np.concatenate(R0s), np.concatenate(t0s), np.concatenate(ts), np.concatenate(os_)


def _extra_pass(previous, template_arrays, objects, tidx, oidx, R0, t0, lo, hi, config, friction):
    """Optimise and filter more candidates; ``previous`` and the result are
    ``(out, tidx, oidx, accepted, qp)`` with the new rows appended."""
    out, t_prev, o_prev, acc_prev, qp_prev = previous
    new = _optimise_by_shape_bucket(template_arrays, objects, tidx, oidx, R0, t0, lo, hi, config)
    acc, qp = _accept(new, template_arrays.mask[tidx], config, friction)
    return ({k: np.concatenate([out[k], new[k]]) for k in out}, np.concatenate([t_prev, tidx]),
            np.concatenate([o_prev, oidx]), np.concatenate([acc_prev, acc]), np.concatenate([qp_prev, qp]))


def _empty_result(k: int) -> AlignResult:
    """No candidates (no (template, object) pair can align)."""
    z = np.zeros(0)
    return AlignResult(template_index=np.zeros(0, np.int64), object_index=np.zeros(0, np.int64),
                       object_id=np.zeros(0, dtype=str), object_pos=np.zeros((0, 3)), object_quat=np.zeros((0, 4)),
                       object_scale=z, contact_error=z, normal_error=z, penetration=z, qp_residual=z,
                       accepted=np.zeros(0, bool), selected=np.zeros(0, bool), surface_points=np.zeros((0, k, 3)),
                       surface_normals=np.zeros((0, k, 3)), contact_mask=np.zeros((0, k), bool))


def compatible_pairs(template_arrays: TemplateArrays, objects: Sequence, scale_hi: float,
                     slack: float = 0.0) -> np.ndarray:
    """(template, object) index pairs (M, 2) whose template contacts can all lie on the object:
    the contacts' largest pairwise distance must not exceed the object's bounding-box diagonal
    at the largest scale (plus ``slack``, m). Skipping the rest (a power sphere on a marble)
    changes no result, only what stage 1 spends."""
    diag = np.array([np.linalg.norm(np.ptp(o.bounds(1.0), axis=0)) for o in objects]) * scale_hi + slack
    out = []
    for t in range(len(template_arrays.contacts)):
        p = template_arrays.contacts[t][template_arrays.mask[t]]
        span = np.max(np.linalg.norm(p[:, None] - p[None], axis=-1))
        out.extend((t, o) for o in np.flatnonzero(span <= diag))
    return np.array(out, dtype=np.int64).reshape(-1, 2)


def align(hand, templates, objects, *, n_seeds: int, seed: int, scale_range=(0.8, 1.2),
          config: AlignConfig = AlignConfig(), template_arrays: TemplateArrays | None = None,
          protocol: ValidationProtocol | None = None) -> AlignResult:
    """Stage 1 for every (template, object) pair with ``n_seeds`` seeds each; see module docstring.

    ``templates``: :class:`dexfactory.synth.templates.Template` list for ``hand``; ``objects``:
    ``ObjectAsset`` list. ``scale_range`` = (lo, hi) bounds the object scale (lo == hi fixes it).
    ``protocol`` (default: the standard one) gives the friction of the stage-1 QP.
    """
    friction = (protocol or ValidationProtocol()).physics.qp_friction()
    lo, hi = float(scale_range[0]), float(scale_range[1])
    if not (0 < lo <= hi):
        raise ConfigError(f"align: scale_range must satisfy 0 < lo <= hi, got {scale_range}")
    if n_seeds < 1:
        raise ConfigError(f"align: n_seeds must be >= 1, got {n_seeds}")
    if template_arrays is None:
        from dexfactory.synth.templates import template_arrays as build_template_arrays
        template_arrays = build_template_arrays(hand, templates)
    from dexfactory.synth.templates import template_id

    rng = pair_generators(seed, [template_id(t) for t in templates], [o.id for o in objects])
    pairs = compatible_pairs(template_arrays, objects, hi, slack=2 * config.max_contact_error)
    if len(pairs) == 0:
        return _empty_result(template_arrays.mask.shape[1])
    R0, t0 = make_seeds(template_arrays, objects, pairs, n_seeds, partial(rng, "first"), 0.5 * (lo + hi),
                        config.in_plane_rotations)
    tidx = np.repeat(pairs[:, 0], n_seeds)
    oidx = np.repeat(pairs[:, 1], n_seeds)
    out = _optimise_by_shape_bucket(template_arrays, objects, tidx, oidx, R0, t0, lo, hi, config)
    extent = np.array([o.extent(1.0) for o in objects])
    accepted, qp = _accept(out, template_arrays.mask[tidx], config, friction)
    retry = _retry_pairs(out, accepted, tidx, oidx, config)
    if len(retry):
        # A template with few seeds per pair can miss its basins everywhere (one surface point per
        # pair at 8 seeds); try its most promising pairs again before giving up on its type.
        R0b, t0b = make_seeds(template_arrays, objects, retry, config.retry_seeds, partial(rng, "retry"), 0.5 * (lo + hi),
                              config.in_plane_rotations)
        tb, ob = np.repeat(retry[:, 0], config.retry_seeds), np.repeat(retry[:, 1], config.retry_seeds)
        out, tidx, oidx, accepted, qp = _extra_pass((out, tidx, oidx, accepted, qp), template_arrays, objects,
                                                    tb, ob, R0b, t0b, lo, hi, config, friction)
    near = (_near_miss_seeds(out, qp, accepted, tidx, oidx, config, partial(rng, "near_miss"))
            if config.near_miss_seeds else None)
    if near is not None:
        # A template whose closest poses sit just past a threshold is in the right basin (its
        # seeds may all have faced the wrong side of the object): seed around those poses.
        R0b, t0b, tb, ob = near
        out, tidx, oidx, accepted, qp = _extra_pass((out, tidx, oidx, accepted, qp), template_arrays, objects,
                                                    tb, ob, R0b, t0b, lo, hi, config, friction)
    if config.resample_seeds and accepted.any():
        # Second pass: a pair that aligned once tends to align again near that pose, while most
        # pairs never align at all; spend the extra seeds where the first pass found a basin.
        R0b, t0b, tb, ob = _resample_seeds(out, accepted, tidx, oidx, config, partial(rng, "resample"),
                                           [o.category for o in objects])
        out, tidx, oidx, accepted, qp = _extra_pass((out, tidx, oidx, accepted, qp), template_arrays, objects,
                                                    tb, ob, R0b, t0b, lo, hi, config, friction)
    mask = template_arrays.mask[tidx]
    quat = mat_to_quat(out["R"])
    selected = np.zeros(len(tidx), bool)
    for ti, oi in pairs:
        rows = np.flatnonzero(accepted & (tidx == ti) & (oidx == oi))
        if len(rows) == 0:
            continue
        feats = pose_features(out["t"][rows], quat[rows], out["s"][rows],
                              np.full(len(rows), extent[oi]), config.rotation_weight)
        start = int(np.argmin(out["contact_error"][rows]))
        selected[rows[farthest_point_indices(feats, config.keep_per_pair, start)]] = True
    return AlignResult(
        template_index=tidx, object_index=oidx,
        object_id=np.array([objects[o].id for o in oidx]),
        object_pos=out["t"].astype(np.float64), object_quat=quat, object_scale=out["s"].astype(np.float64),
        contact_error=out["contact_error"], normal_error=out["normal_error"],
        penetration=out["penetration"], qp_residual=qp, accepted=accepted, selected=selected,
        surface_points=out["surface_points"], surface_normals=out["surface_normals"], contact_mask=mask,
    )
