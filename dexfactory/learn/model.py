"""The type-conditioned grasp generator: networks, losses and the sampler (flax linen + JAX).

Why flax **linen**: its parameters are one plain pytree of arrays, so the jit'd training step,
optax and Orbax all see the same tree, a checkpoint is that tree, and a resumed run restores it
against ``jax.eval_shape`` of the initialiser with nothing else to rebuild (nnx's mutable
module objects would have to be split and merged around each of those).

Why **flow matching** for the root pose: a grasp type on one object has many valid root poses
(around a ball, along a can), so a regression head would average them into one that touches
nothing. Conditional flow matching (rectified flow: straight paths from noise to data) learns a
velocity field with a plain MSE loss, needs no invertible architecture (unlike a normalising
flow) and no noise schedule (unlike diffusion), and samples in a few dozen Euler steps.

The parts:

* a PointNet encoder over each object's unit-scale surface points and normals (max and mean
  pooled); the grasp's object scale enters the condition as a number, so each object is encoded
  once per step, not once per row;
* a learned embedding of the Feix type (ids 1..33; id 0 = "no type", which the type-blind
  baseline uses for every row);
* the flow: a velocity field over the 9-D root pose (position + 6-D rotation) given the
  condition and the time;
* the joint heads: pregrasp, grasp and squeeze joints (normalised to [-1, 1]) given the
  condition and the root pose (teacher-forced with the data's pose in training, the flow's
  sample when generating).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from dexfactory.errors import DexfactoryError
from dexfactory.learn.config import ModelConfig

try:
    import flax.linen as nn
except ImportError as exc:  # flax is the `learn` extra, not a core dependency
    raise DexfactoryError("the grasp generator needs flax: pip install 'dexfactory[learn]'") from exc

POSE_DIM = 9  # root position (3) + rotation as two matrix columns (6)
NUM_TYPE_IDS = 34  # Feix ids 1..33 and 0 = no type


class MLP(nn.Module):
    """SiLU MLP with LayerNorm'd hidden layers."""

    hidden: int
    depth: int
    out: int

    @nn.compact
    def __call__(self, x):
        for _ in range(self.depth):
            x = nn.silu(nn.LayerNorm()(nn.Dense(self.hidden)(x)))
        return nn.Dense(self.out)(x)


class PointEncoder(nn.Module):
    """PointNet: a shared per-point MLP, then max- and mean-pooling over the points."""

    width: int

    @nn.compact
    def __call__(self, points):  # (O, P, 6) -> (O, width)
        h = nn.silu(nn.Dense(self.width // 2)(points))
        h = nn.silu(nn.Dense(self.width)(h))
        g = jnp.concatenate([h.max(axis=-2), h.mean(axis=-2)], axis=-1)
        return nn.Dense(self.width)(nn.silu(nn.Dense(self.width)(g)))


def time_features(t, n: int = 8):
    """Sinusoidal features of the flow time t in [0, 1], (B,) -> (B, 2n)."""
    freqs = jnp.pi * 2.0 ** jnp.arange(n)
    return jnp.concatenate([jnp.sin(t[:, None] * freqs), jnp.cos(t[:, None] * freqs)], axis=-1)


class GraspGenerator(nn.Module):
    """Object points + Feix type -> root-pose velocity field and joint configurations."""

    cfg: ModelConfig
    dof: int

    def setup(self):
        self.encoder = PointEncoder(self.cfg.encoder_width)
        self.type_embed = nn.Embed(NUM_TYPE_IDS, self.cfg.type_dim)
        self.flow = MLP(self.cfg.hidden, self.cfg.depth, POSE_DIM)
        self.joints = MLP(self.cfg.hidden, self.cfg.depth, 3 * self.dof)

    def encode(self, points):
        """Per-object features, (O, P, 6) -> (O, width)."""
        return self.encoder(points)

    def condition(self, obj_features, row_object, scale, type_id):
        """Per-row condition: the row's object features, its scale and its type embedding."""
        return jnp.concatenate([obj_features[row_object], (scale[:, None] - 1.0) * 10.0, self.type_embed(type_id)], axis=-1)

    def velocity(self, cond, x, t):
        """Flow velocity at pose ``x`` (B, 9) and time ``t`` (B,)."""
        return self.flow(jnp.concatenate([cond, x, time_features(t)], axis=-1))

    def joint_configs(self, cond, pose):
        """Normalised pregrasp, grasp, squeeze joints (B, 3 dof) for root pose ``pose`` (B, 9)."""
        return self.joints(jnp.concatenate([cond, pose], axis=-1))

    def __call__(self, points, row_object, scale, type_id, x, t, pose):
        cond = self.condition(self.encode(points), row_object, scale, type_id)
        return self.velocity(cond, x, t), self.joint_configs(cond, pose)


def losses(model: GraspGenerator, params, batch, key):
    """Flow-matching MSE on the root pose and MSE on the joints, for one batch.

    ``batch``: points (O, P, 6), row_object (B,), scale (B,), type_id (B,), pose (B, 9),
    joints (B, 3 dof).
    """
    k0, k1 = jax.random.split(key)
    x1 = batch["pose"]
    x0 = jax.random.normal(k0, x1.shape)
    t = jax.random.uniform(k1, (x1.shape[0],))
    xt = (1.0 - t[:, None]) * x0 + t[:, None] * x1
    v, q = model.apply(params, batch["points"], batch["row_object"], batch["scale"], batch["type_id"], xt, t, x1)
    flow = jnp.mean(jnp.sum((v - (x1 - x0)) ** 2, axis=-1))
    joint = jnp.mean(jnp.sum((q - batch["joints"]) ** 2, axis=-1)) / 3.0
    return flow, joint


def sample(model: GraspGenerator, params, points, row_object, scale, type_id, key, steps: int):
    """Generate root poses (B, 9) by Euler integration of the flow, then their joints (B, 3 dof)."""
    cond = model.apply(params, points, row_object, scale, type_id,
                       method=lambda m, p, r, s, ty: m.condition(m.encode(p), r, s, ty))
    x = jax.random.normal(key, (row_object.shape[0], POSE_DIM))
    dt = 1.0 / steps

    def step(i, x):
        t = jnp.full((x.shape[0],), i * dt)
        return x + dt * model.apply(params, cond, x, t, method=GraspGenerator.velocity)

    x = jax.lax.fori_loop(0, steps, step, x)
    return x, model.apply(params, cond, x, method=GraspGenerator.joint_configs)
