"""Configuration of sim demonstration episodes (pydantic; YAML via ``dexfactory.yamlconfig``)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Literal

import pydantic

from dexfactory.tactile.config import TactileConfig
from dexfactory.yamlconfig import load_model

CameraName = Literal["overview", "wrist", "overhead"]
#: Phases of an episode in time order (the first seed's episode structure; hold is part of the lift).
PHASES = ("approach", "pregrasp", "grasp", "lift", "hold", "place")


class EpisodeConfig(pydantic.BaseModel):
    """How each episode is rolled out, recorded and judged."""

    model_config = pydantic.ConfigDict(extra="forbid")
    control_hz: float = pydantic.Field(20.0, gt=0, description="control (action) rate and the episode timeline")
    timestep: float = pydantic.Field(
        0.002, gt=0, le=0.004,
        description="s; physics step. 2 ms divides the 50 ms control period and the 10 ms joint-state period")
    joint_hz: float = pydantic.Field(100.0, gt=0, description="joint position / torque source rate")
    tactile_hz: float = pydantic.Field(30.0, gt=0, description="tactile source rate")
    cameras: list[CameraName] = pydantic.Field(["overview", "wrist"], description="overview at 45°, wrist, overhead")
    width: int = pydantic.Field(640, ge=16, le=4096)
    height: int = pydantic.Field(480, ge=16, le=4096)
    depth: bool = pydantic.Field(True, description="store depth images (uint16 mm) next to RGB")
    randomization: str = pydantic.Field("default", description="randomisation preset name or path")
    seed: int = 0
    # Phase durations (s).
    approach_s: float = pydantic.Field(1.0, gt=0)
    pregrasp_s: float = pydantic.Field(0.5, gt=0)
    grasp_s: float = pydantic.Field(0.4, gt=0, description="pregrasp -> grasp joint targets")
    squeeze_s: float = pydantic.Field(0.4, gt=0, description="grasp -> squeeze joint targets (end of the grasp phase)")
    lift_s: float = pydantic.Field(1.0, gt=0)
    hold_s: float = pydantic.Field(2.0, gt=0, description="success needs the object held this long at height")
    place_s: float = pydantic.Field(1.0, gt=0, description="back down to the table")
    release_s: float = pydantic.Field(0.5, gt=0, description="fingers back to the pregrasp (end of the place phase)")
    approach_height: float = pydantic.Field(0.10, ge=0, description="m; the hand starts this far above the pregrasp pose")
    pregrasp_height: float = pydantic.Field(0.02, ge=0, description="m; the approach ends this far above the grasp pose")
    lift_height: float = pydantic.Field(0.10, gt=0, description="m; target height of the lift")
    lift_tolerance: float = pydantic.Field(0.02, ge=0, description="m; the object must stay within this of the target")
    # Sim contacts penetrate ~0.1 mm: the gel surface sits 1 mm out so contacts pass the 0.5 mm threshold.
    tactile: TactileConfig = TactileConfig(surface_offset=0.001)

    @pydantic.model_validator(mode="after")
    def _rates_divide(self) -> "EpisodeConfig":
        for name, hz in (("control_hz", self.control_hz), ("joint_hz", self.joint_hz)):
            steps = 1.0 / (hz * self.timestep)
            if abs(steps - round(steps)) > 1e-6:
                raise ValueError(f"{name} {hz} Hz is not a whole number of {self.timestep} s physics steps")
        if len(set(self.cameras)) != len(self.cameras):
            raise ValueError(f"cameras {self.cameras} name one camera twice")
        return self

    @classmethod
    def from_yaml(cls, path: str | Path, **overrides) -> "EpisodeConfig":
        """Load a YAML (any subset of the fields); ``overrides`` (not None) win."""
        return load_model(path, cls, **overrides)

    @property
    def substeps(self) -> int:
        """Physics steps per control period."""
        return int(round(1.0 / (self.control_hz * self.timestep)))

    @property
    def joint_every(self) -> int:
        """Physics steps between joint-state samples."""
        return int(round(1.0 / (self.joint_hz * self.timestep)))

    def phase_bounds(self) -> dict[str, tuple[float, float]]:
        """(start, end) time of each phase, s."""
        durations = {"approach": self.approach_s, "pregrasp": self.pregrasp_s, "grasp": self.grasp_s + self.squeeze_s,
                     "lift": self.lift_s, "hold": self.hold_s, "place": self.place_s + self.release_s}
        out, t = {}, 0.0
        for p in PHASES:
            out[p] = (t, t + durations[p])
            t += durations[p]
        return out

    @property
    def duration(self) -> float:
        return self.phase_bounds()["place"][1]

    @property
    def n_steps(self) -> int:
        """Control ticks of an episode."""
        return int(round(self.duration * self.control_hz))

    def digest(self) -> str:
        """Hash of the config (a resumed job must use the same one)."""
        return hashlib.sha256(json.dumps(self.model_dump(mode="json"), sort_keys=True).encode()).hexdigest()[:16]
