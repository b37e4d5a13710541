"""Configuration of the grasp-and-lift environment and its PPO training (pydantic; YAML via ``yamlconfig``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pydantic

from dexfactory.protocol import PhysicsOptions
from dexfactory.tactile.config import TactileConfig
from dexfactory.yamlconfig import load_model


class EnvConfig(pydantic.BaseModel):
    """The grasp-and-lift task: timing, action limits, success, reward weights, physics."""

    model_config = pydantic.ConfigDict(extra="forbid")
    object: str | None = pydantic.Field(
        None, description="object id to train on (default: the one with the most selected grasps)")
    control_hz: float = pydantic.Field(20.0, gt=0, description="action rate; physics steps per action = 1/(hz*timestep)")
    episode_steps: int = pydantic.Field(100, ge=1, description="control steps per episode (5 s at 20 Hz)")
    joint_delta: float = pydantic.Field(0.1, gt=0, description="rad; largest joint-target change per action")
    lift_speed: float = pydantic.Field(0.1, gt=0, description="m/s; largest wrist (mocap) speed up or down")
    max_lift: float = pydantic.Field(0.15, gt=0, description="m; the wrist rises at most this far above its start")
    target_height: float = pydantic.Field(0.10, gt=0, description="m; lift the object this far above where it rested")
    height_tolerance: float = pydantic.Field(0.02, ge=0, description="m; 'at the target' within this")
    hold_steps: int = pydantic.Field(20, ge=1, description="control steps at the target height in a row for success")
    eject_distance: float = pydantic.Field(
        0.08, gt=0, description="m; the object this much farther from the palm than at reset ends the episode")
    contact_margin: float = pydantic.Field(0.002, ge=0, description="m; a finger touches when a pair is closer than this")
    w_contact: float = pydantic.Field(0.5, description="reward per step x fraction of fingers touching the object")
    w_prior: float = pydantic.Field(0.5, ge=0, description="penalty per step x mean rad of the targets from the grasp's")
    w_lift: float = pydantic.Field(2.0, description="reward per step x object rise / target height (clipped to [0, 1])")
    w_hold: float = pydantic.Field(1.0, description="reward per step at the target height")
    w_success: float = pydantic.Field(5.0, description="reward once, on the step that completes the hold")
    w_eject: float = pydantic.Field(10.0, ge=0, description="penalty on the step the object is ejected")
    w_limit: float = pydantic.Field(1.0, ge=0, description="penalty x rad the raw targets were asked past the safe range")
    tactile: TactileConfig | None = pydantic.Field(
        None, description="per-fingertip tactile forces in the observation (the tactile module's pads, this grid, "
        "threshold, stiffness, surface offset); None: none. An env step's size: e.g. {width: 8, height: 6, "
        "surface_offset: 0.001} (rigid contacts press ~0.1 mm; the offset lets the pads read them)")
    randomization: str = pydantic.Field(
        "default", description="randomisation preset (name in randomization/ or a YAML path); 'none' for nominal physics")
    worlds: int = pydantic.Field(64, ge=1, description="distinct worlds drawn from the preset (seeded by the run's seed); "
                                 "each reset picks one")
    # The protocol's 4 ms step does not divide the 50 ms control period; 2.5 ms does (20 steps).
    physics: dict[str, Any] = pydantic.Field(
        default_factory=lambda: {"timestep": 0.0025},
        description="PhysicsOptions fields overriding the protocol's tabletop physics (gravity on), e.g. solver")

    @pydantic.field_validator("physics")
    @classmethod
    def _physics_fields(cls, v: dict) -> dict:
        PhysicsOptions.model_validate({**PhysicsOptions().model_dump(), **v})  # names a bad field
        return v

    @pydantic.model_validator(mode="after")
    def _rate_divides(self) -> "EnvConfig":
        steps = 1.0 / (self.control_hz * self.physics_options().timestep)
        if abs(steps - round(steps)) > 1e-6 or round(steps) < 1:
            raise ValueError(f"control_hz {self.control_hz} is not a whole number of "
                             f"{self.physics_options().timestep} s physics steps; change control_hz or physics.timestep")
        return self

    def physics_options(self) -> PhysicsOptions:
        """The environment's physics: the protocol's tabletop physics (gravity on) with ``physics`` applied.

        Returns:
          A validated :class:`PhysicsOptions`.
        """
        base = PhysicsOptions().model_copy(update={"gravity": (0.0, 0.0, -9.81)})
        return PhysicsOptions.model_validate({**base.model_dump(), **self.physics})

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        return int(round(1.0 / (self.control_hz * self.physics_options().timestep)))


class PPOConfig(pydantic.BaseModel):
    """brax PPO's settings (``brax.training.agents.ppo.train`` arguments of the same names)."""

    model_config = pydantic.ConfigDict(extra="forbid")
    num_timesteps: int = pydantic.Field(20_000_000, ge=1)
    num_envs: int = pydantic.Field(2048, ge=1)
    unroll_length: int = pydantic.Field(10, ge=1)
    batch_size: int = pydantic.Field(256, ge=1)
    num_minibatches: int = pydantic.Field(32, ge=1)
    num_updates_per_batch: int = pydantic.Field(4, ge=1)
    learning_rate: float = pydantic.Field(3e-4, gt=0)
    entropy_cost: float = pydantic.Field(1e-2, ge=0)
    discounting: float = pydantic.Field(0.97, gt=0, le=1)
    reward_scaling: float = pydantic.Field(1.0, gt=0)
    clipping_epsilon: float = pydantic.Field(0.2, gt=0)
    max_grad_norm: float | None = 1.0
    normalize_observations: bool = True
    init_noise_std: float = pydantic.Field(1.0, gt=0, description="the policy's initial action noise (pre-tanh)")
    policy_hidden: list[int] = pydantic.Field([256, 256, 128])
    value_hidden: list[int] = pydantic.Field([256, 256, 128])
    num_checkpoints: int = pydantic.Field(
        10, ge=1, description="checkpoints (and metric lines) over the run: brax's num_evals")

    @pydantic.model_validator(mode="after")
    def _batch_fits(self) -> "PPOConfig":
        if (self.batch_size * self.num_minibatches) % self.num_envs:
            raise ValueError(f"batch_size x num_minibatches ({self.batch_size * self.num_minibatches}) must be a "
                             f"multiple of num_envs ({self.num_envs}); brax PPO splits the envs' unrolls that way")
        return self

    @property
    def steps_per_update(self) -> int:
        """Environment steps of one PPO training step (every minibatch of one batch)."""
        return self.batch_size * self.unroll_length * self.num_minibatches


class RLConfig(pydantic.BaseModel):
    """A training run: environment, PPO, seed, where the grasps come from."""

    model_config = pydantic.ConfigDict(extra="forbid")
    grasps: str | None = pydantic.Field(None, description="synthesis job directory whose validated grasps seed resets")
    seed: int = 0
    env: EnvConfig = EnvConfig()
    ppo: PPOConfig = PPOConfig()

    @classmethod
    def from_yaml(cls, path: str | Path, **overrides) -> "RLConfig":
        """Load a YAML (any subset of the fields); ``overrides`` (not None) win.

        Args:
          path: the YAML file.
          **overrides: top-level fields (CLI flags).

        Returns:
          The validated config (errors name the file and field).
        """
        return load_model(path, cls, **overrides)
