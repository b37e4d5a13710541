"""pydantic configs of the mixing layer: gap policy, budget allocation, hybrid recipes (YAML by name or path)."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from dexfactory.resources import resolve
from dexfactory.yamlconfig import load_model


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class GapPolicy(_Strict):
    """When a (hand, type) transfers badly enough to get real-collection budget.

    The default is the first seed's rule: sim success above 80 % and real success below 40 %.
    """

    sim_above: float = Field(0.8, ge=0, le=1)
    real_below: float = Field(0.4, ge=0, le=1)
    min_trials: int = Field(10, ge=1, description="fewer real (or sim) trials than this: flagged, no gap claimed")
    confidence: float = Field(0.95, gt=0, lt=1)
    per_category_min_trials: int = Field(10, ge=1, description="a (type, category) cell gets its own row from this many trials")
    sim_metric: Literal["success", "soft_success"] = "success"


class AllocationConfig(_Strict):
    """How a real-demonstration budget is spread over (type, category) cells (∝ gap × uncertainty)."""

    budget: int = Field(200, ge=0, description="total real demonstrations")
    demos_per_hour: float = Field(25.0, gt=0)
    floor: int = Field(0, ge=0, description="demos every cell with trials gets at least")
    cap: int = Field(100, ge=1, description="most demos one cell gets")
    min_gap: float = Field(0.0, ge=0, le=1, description="cells with a smaller gap get only the floor")
    by: Literal["type", "type_category"] = "type_category"
    session_template: str = "precision_gap"

    @model_validator(mode="after")
    def _floor_below_cap(self):
        if self.floor > self.cap:
            raise ValueError(f"floor ({self.floor}) is above cap ({self.cap}); lower the floor or raise the cap")
        return self


class TypeWeight(_Strict):
    sim: float | None = Field(None, ge=0)
    real: float | None = Field(None, ge=0)


class Recipe(_Strict):
    """A hybrid-dataset recipe (``real_finetune/recipes/<name>.yaml``)."""

    name: str = "hybrid"
    types: tuple[str | int, ...] = ()          # empty: every type in the inputs
    base_real_weight: float = Field(0.2, ge=0, le=1, description="real share of a type with no measured gap")
    gap_gain: float = Field(1.0, ge=0, description="real share grows by this x the type's gap")
    max_real_weight: float = Field(0.9, ge=0, le=1)
    overrides: dict[str, TypeWeight] = {}       # Feix name or id -> fixed sim/real shares
    tactile: Literal["mask", "proxy"] = "mask"  # sim tactile: masked (real alone trains it) or kept as a proxy
    vision_proprio: Literal["sim+real", "sim", "real"] = "sim+real"
    sim_success_only: bool = True
    split_targets: dict[str, int] = {"train": 80, "val": 10, "test": 10}
    seed: int = 0

    @field_validator("split_targets")
    @classmethod
    def _splits(cls, v):
        if set(v) != {"train", "val", "test"} or min(v.values()) < 0 or sum(v.values()) <= 0:
            raise ValueError("split_targets needs train, val and test counts >= 0 (not all 0)")
        return v


def load_policy(name_or_path: str | Path | None = None) -> GapPolicy:
    return GapPolicy() if name_or_path is None else load_model(Path(name_or_path), GapPolicy)


def load_allocation(name_or_path: str | Path | None = None, **overrides) -> AllocationConfig:
    if name_or_path is None:
        return AllocationConfig(**{k: v for k, v in overrides.items() if v is not None})
    return load_model(Path(name_or_path), AllocationConfig, **{k: v for k, v in overrides.items() if v is not None})


def load_recipe(name_or_path: str | Path) -> Recipe:
    """A recipe by name (``real_finetune/recipes/``) or path."""
    return load_model(resolve("real_finetune", name_or_path, subdir="recipes"), Recipe)
