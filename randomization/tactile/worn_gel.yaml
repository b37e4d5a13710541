# Tactile noise preset: a worn gel pad near the end of its life (the first seed: replace
# DIGIT gels every 2,000-3,000 grasps; degraded gel gives increasingly blurry images).
# All lengths in metres.
name: worn_gel
description: worn gel after ~2,500 grasps; blurry, drifting baseline, a few dead taxels
blur_sigma: 0.0008      # 0.8 mm Gaussian spread: contact edges smear over ~1.3 taxels at 32x24
offset_std: 0.00005     # 50 um initial baseline offset (stale no-contact reference image)
drift_step: 0.000004    # 4 um per frame random walk
taxel_noise: 0.00003    # 30 um white noise per taxel per frame
dead_fraction: 0.02     # 2 % of taxels read 0 (dark spots / delamination)
