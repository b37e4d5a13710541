"""Configs of the grasp generator: model shape, training run, fine-tuning (pydantic, from YAML).

The shipped recipes live in ``real_finetune/learn/`` (``default``: a pretraining run sized for a
CPU, ``finetune``: fewer steps at a lower rate from a pretrained checkpoint); a user passes a
name from there or a path to their own YAML, and CLI flags override fields.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import pydantic

from dexfactory.errors import ConfigError
from dexfactory.resources import resolve, tree
from dexfactory.yamlconfig import format_validation_error, read_yaml


class ModelConfig(pydantic.BaseModel):
    """Sizes of the network (see :mod:`dexfactory.learn.model`)."""

    model_config = pydantic.ConfigDict(extra="forbid")
    points: int = pydantic.Field(256, ge=16, description="surface points per object (point-cloud encoder input)")
    encoder_width: int = pydantic.Field(128, ge=8)
    type_dim: int = pydantic.Field(32, ge=1, description="width of the learned Feix-type embedding")
    hidden: int = pydantic.Field(256, ge=16, description="width of the flow and joint-head MLPs")
    depth: int = pydantic.Field(3, ge=1, description="hidden layers of the flow and joint-head MLPs")
    flow_steps: int = pydantic.Field(32, ge=1, description="Euler steps when sampling a root pose from the flow")
    # False trains the type-blind baseline: every row gets the 'no type' embedding.
    type_conditioning: bool = True


class TrainConfig(pydantic.BaseModel):
    """One training (or fine-tuning) run."""

    model_config = pydantic.ConfigDict(extra="forbid")
    steps: int = pydantic.Field(2000, ge=1)
    batch_size: int = pydantic.Field(256, ge=1)
    learning_rate: float = pydantic.Field(1e-3, gt=0)
    warmup_steps: int = pydantic.Field(100, ge=0)
    weight_decay: float = pydantic.Field(1e-4, ge=0)
    joint_loss_weight: float = pydantic.Field(1.0, ge=0)
    seed: int = 0
    checkpoint_every: int = pydantic.Field(250, ge=1)
    keep_checkpoints: int = pydantic.Field(2, ge=1)
    log_every: int = pydantic.Field(50, ge=1)
    success_only: bool = pydantic.Field(True, description="train on grasps that passed the six-direction test")
    holdout_objects: list[str] | None = pydantic.Field(
        None, description="object ids kept out of training for `evaluate` (default: every holdout_every-th object id)")
    holdout_every: int = pydantic.Field(4, ge=2)
    objects: str | None = pydantic.Field(None, description="object set the data's object ids come from (default: the job's)")
    hybrid_split: Literal["train", "val", "test", "all"] = pydantic.Field(
        "train", description="split of a hybrid build (`dexfactory mix` output) to train on")


class LearnConfig(pydantic.BaseModel):
    """A recipe file: ``model:`` and ``train:`` sections."""

    model_config = pydantic.ConfigDict(extra="forbid")
    model: ModelConfig = ModelConfig()
    train: TrainConfig = TrainConfig()


def recipe_path(name_or_path: str | Path) -> Path:
    """A recipe by name (``default``, ``finetune``, ``small``) from ``real_finetune/learn/`` or a YAML path."""
    return resolve("real_finetune", name_or_path, "learn")


def list_recipes() -> list[str]:
    """Names of the shipped recipes."""
    return sorted(p.stem for p in (tree("real_finetune") / "learn").glob("*.yaml"))


def load_learn_config(name_or_path: str | Path = "default", **train_overrides) -> LearnConfig:
    """Read a recipe and apply ``train_overrides`` (CLI flags; ``None`` leaves a field as it is).

    Raises:
      ConfigError: naming the file and the field that does not validate.
    """
    path = recipe_path(name_or_path)
    data = read_yaml(path)
    train = dict(data.get("train") or {})
    train.update({k: v for k, v in train_overrides.items() if v is not None})
    data["train"] = train
    try:
        return LearnConfig.model_validate(data)
    except pydantic.ValidationError as exc:
        raise ConfigError(format_validation_error(str(path), exc)) from exc
