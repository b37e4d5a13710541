"""Configuration of the tactile proxy: grid resolution, pad thickness, contact threshold, stiffness."""

from __future__ import annotations

from pathlib import Path

import pydantic

from dexfactory.yamlconfig import load_model

#: Default pad pressure per metre of indentation (N/m^3 = Pa/m). A linear elastic gel of
#: Young's modulus E and thickness T under uniaxial strain depth/T gives pressure E*depth/T,
#: so stiffness = E/T. Silicone gels of GelSight/DIGIT pads have E of roughly 0.1-0.3 MPa; with
#: E = 0.2 MPa and T = 3 mm, stiffness = 6.7e7 N/m^3. A 10 mm sphere pressed 1 mm then reads
#: about 2 N, the order of a firm fingertip press.
DEFAULT_STIFFNESS = 0.2e6 / 0.003


class TactileConfig(pydantic.BaseModel):
    """How a tactile frame is rendered. Frozen (hashable) so it can be a static jit argument."""

    model_config = pydantic.ConfigDict(frozen=True, extra="forbid")

    width: int = pydantic.Field(32, ge=2, le=4096, description="taxels along the pad x axis (W)")
    height: int = pydantic.Field(24, ge=2, le=4096, description="taxels along the pad y axis (H)")
    thickness: float = pydantic.Field(
        0.003, gt=0, le=0.05, description="m; elastic pad thickness: depth is clipped to it; uint8 full scale"
    )
    contact_threshold: float = pydantic.Field(
        0.0005, ge=0, description="m; a taxel is in contact where depth exceeds this (seed: 0.5 mm)"
    )
    stiffness: float = pydantic.Field(
        DEFAULT_STIFFNESS, gt=0, description="N/m^3; pressure per metre of depth (force = k * depth * taxel area)"
    )
    surface_offset: float = pydantic.Field(
        0.0, ge=0, le=0.01,
        description="m; moves the undeformed gel surface this far out along the pad normal. 0 = the pad "
        "frame's surface (hand.yaml). Rigid sim contacts penetrate only ~0.1 mm, so contact maps of "
        "simulated grasps need an offset (about 1 mm) to pass the 0.5 mm threshold; see docs/tactile.md",
    )
    pad_size: tuple[float, float] = pydantic.Field(
        (0.020, 0.016), description="m; pad (w, h) used where a sensor gives no size of its own"
    )

    @pydantic.field_validator("pad_size")
    @classmethod
    def _positive_size(cls, value: tuple[float, float]) -> tuple[float, float]:
        if value[0] <= 0 or value[1] <= 0:
            raise ValueError("pad_size must be two positive lengths in metres, e.g. [0.020, 0.016]")
        return value

    @classmethod
    def from_yaml(cls, path: str | Path, **overrides) -> "TactileConfig":
        """Load a config YAML (any subset of the fields), with CLI-style overrides.

        Args:
          path: the YAML file.
          **overrides: field values that win over the file's (None: not given).

        Returns:
          The :class:`TactileConfig`.

        Raises:
          ConfigError: invalid YAML (file and field named).
        """
        return load_model(path, cls, **overrides)
