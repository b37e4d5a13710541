"""Domain-randomisation presets (``randomization/<name>.yaml``) and per-world draws.

A preset gives a uniform range per physical parameter; ``draw`` turns it into one value per
world. Fields left out of a preset are not randomised (the protocol's nominal value is used),
which is how ``none.yaml`` turns everything off.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np
import pydantic

from dexfactory.errors import ConfigError
from dexfactory.protocol import PhysicsOptions
from dexfactory.resources import resolve
from dexfactory.yamlconfig import load_model


class Range(pydantic.BaseModel):
    """A closed uniform range ``[min, max]``."""

    model_config = pydantic.ConfigDict(extra="forbid")
    min: float
    max: float

    @pydantic.model_validator(mode="after")
    def _ordered(self) -> "Range":
        if self.min > self.max:
            raise ValueError(f"min ({self.min}) is greater than max ({self.max}); swap them")
        return self


class RandomizationPreset(pydantic.BaseModel):
    """Ranges per randomised parameter; ``None`` means 'use the nominal value'."""

    model_config = pydantic.ConfigDict(extra="forbid")
    name: str = "custom"
    object_scale: Range | None = None
    friction: Range | None = None
    object_mass: Range | None = None
    actuator_gain: Range | None = None
    joint_damping: Range | None = None
    table_height: Range | None = None
    camera_pos_noise: Range | None = None
    camera_rot_noise_deg: Range | None = None
    light_intensity: Range | None = None
    tactile_noise: str = "none"


@dataclass(frozen=True)
class WorldParams:
    """Per-world physical parameters, one row per world (NaN-free; nominal where not randomised)."""

    friction: np.ndarray  # (W,) sliding friction of hand-object pairs
    object_mass: np.ndarray  # (W,) kg
    actuator_gain: np.ndarray  # (W,) x kp
    joint_damping: np.ndarray  # (W,) x damping
    table_height: np.ndarray  # (W,) m offset
    object_scale: np.ndarray  # (W,) x nominal (geometry; engines apply it by model variant)
    camera_pos_noise: np.ndarray  # (W,)
    camera_rot_noise_deg: np.ndarray  # (W,)
    light_intensity: np.ndarray  # (W,)
    # (W,) int: which member of a ``dexfactory.scene.layout.SceneSet`` a world holds (its object
    # and scale as model fields); 0 on a plain scene. Not a drawn parameter: not recorded.
    object_member: np.ndarray | None = None

    def __post_init__(self):
        if self.object_member is None:
            object.__setattr__(self, "object_member", np.zeros(self.friction.shape[0], dtype=np.int64))

    @property
    def n_worlds(self) -> int:
        return int(self.friction.shape[0])

    def with_members(self, members: np.ndarray) -> "WorldParams":
        """The same worlds holding scene-set members ``members`` ((W,) int)."""
        return replace(self, object_member=np.asarray(members, dtype=np.int64).reshape(self.n_worlds))

    def recorded(self) -> dict[str, np.ndarray]:
        """The drawn parameters a grasp record or an episode keeps (not the scale and member,
        which the record holds as geometry)."""
        return {k: v for k, v in self.as_dict().items() if k not in ("object_scale", "object_member")}

    def take(self, index: np.ndarray) -> "WorldParams":
        """Rows ``index`` of every field (for forking and subsetting worlds)."""
        return WorldParams(**{f.name: getattr(self, f.name)[index] for f in fields(self)})

    def as_dict(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def load_preset(name_or_path: str | Path = "default") -> RandomizationPreset:
    """Load a preset by name (``default``, ``none``) or from a YAML path."""
    path = resolve("randomization", name_or_path)
    if path.is_dir():
        raise ConfigError(f"{path} is a directory; name a preset file such as 'default'")
    return load_model(path, RandomizationPreset)


_PROTOCOL = PhysicsOptions()


def nominal(n_worlds: int, *, friction: float = _PROTOCOL.friction[0],
            object_mass: float = _PROTOCOL.object_mass) -> WorldParams:
    """Every world at the protocol's nominal physics.

    Args:
      n_worlds: W, the number of worlds.
      friction: sliding friction of the hand-object pairs (default: the protocol's).
      object_mass: object mass, kg (default: the protocol's).

    Returns:
      :class:`WorldParams` with W rows, every multiplier 1 and every offset 0.
    """
    ones = np.ones(n_worlds)
    zeros = np.zeros(n_worlds)
    return WorldParams(
        friction=friction * ones,
        object_mass=object_mass * ones,
        actuator_gain=ones.copy(),
        joint_damping=ones.copy(),
        table_height=zeros.copy(),
        object_scale=ones.copy(),
        camera_pos_noise=zeros.copy(),
        camera_rot_noise_deg=zeros.copy(),
        light_intensity=ones.copy(),
    )


def draw(
    preset: RandomizationPreset,
    n_worlds: int,
    seed: int | np.random.Generator = 0,
    *,
    friction: float = _PROTOCOL.friction[0],
    object_mass: float = _PROTOCOL.object_mass,
) -> WorldParams:
    """Draw one value per world for every range in ``preset`` (uniform); nominal elsewhere.

    Args:
      preset: the ranges.
      n_worlds: W, the number of worlds.
      seed: an int seed or a generator (same seed, same draw).
      friction: nominal sliding friction where the preset has no range (default: the protocol's).
      object_mass: nominal object mass (kg) where the preset has no range (default: the protocol's).

    Returns:
      :class:`WorldParams` with W rows.
    """
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    base = nominal(n_worlds, friction=friction, object_mass=object_mass).as_dict()
    for name in base:
        r = getattr(preset, name, None)  # object_member is no range
        if r is not None:
            base[name] = rng.uniform(r.min, r.max, size=n_worlds)
    return WorldParams(**base)
