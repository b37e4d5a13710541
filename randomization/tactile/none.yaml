# Tactile noise preset: no degradation. Sim depth maps are passed through unchanged.
name: none
description: ideal sensor; the renderer's depth maps as they are
blur_sigma: 0.0
offset_std: 0.0
drift_step: 0.0
taxel_noise: 0.0
dead_fraction: 0.0
