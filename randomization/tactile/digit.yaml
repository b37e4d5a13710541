# Tactile noise preset: a fresh DIGIT/GelSight pad. All lengths in metres.
# Mild gel spread, a small baseline offset that wanders slowly, and about one uint8 level
# (thickness 3 mm / 255 = 12 um) of per-taxel noise, so a sim stream is never bit-identical
# frame to frame, as a real one is not (keeps flat-line detection meaningful on sim streams).
name: digit
description: fresh gel pad, sensor noise of about one uint8 level
blur_sigma: 0.0002      # 0.2 mm Gaussian spread of an indentation
offset_std: 0.00001     # 10 um initial baseline offset
drift_step: 0.000001    # 1 um per frame random walk (about 5 um/s RMS over a 1 s episode at 30 Hz)
taxel_noise: 0.000015   # 15 um white noise per taxel per frame
dead_fraction: 0.0
