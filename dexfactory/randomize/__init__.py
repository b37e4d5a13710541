"""Domain randomisation: presets from ``randomization/`` and per-world parameter draws."""

from dexfactory.randomize.presets import RandomizationPreset, Range, WorldParams, draw, load_preset, nominal

__all__ = ["RandomizationPreset", "Range", "WorldParams", "draw", "load_preset", "nominal"]
