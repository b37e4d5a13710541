"""A PNG panel of one tactile frame: per finger, the depth map, the contact map, the RGB proxy."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from dexfactory.errors import DexfactoryError
from dexfactory.tactile.config import TactileConfig
from dexfactory.tactile.render import TactileFrame, to_rgb


def tactile_panel(frame: TactileFrame, finger_names: Sequence[str], path: str | Path, *,
                  config: TactileConfig | None = None, pad_size=None, title: str | None = None) -> Path:
    """Write a PNG with one row per sensor of ``frame`` (one world: depth (S, H, W)).

    ``pad_size`` (S, 2) m gives the plotted extents (default the config's); images show the pad
    seen from outside, x to the right, y up, in mm.

    Args:
      frame: one world's frame.
      finger_names: S row labels.
      path: the PNG to write.
      config: grid, threshold and stiffness (default ``TactileConfig()``).
      pad_size: (S, 2) pad extents, m.
      title: figure title.

    Returns:
      ``path``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    config = config or TactileConfig()
    frame = frame.numpy()
    depth = frame.depth
    if depth.ndim != 3:
        raise DexfactoryError(f"tactile_panel: expected one world's depth (S, H, W), got shape {depth.shape}")
    n_sensors = depth.shape[0]
    if len(finger_names) != n_sensors:
        raise DexfactoryError(f"tactile_panel: {n_sensors} sensors but {len(finger_names)} finger names")
    sizes = np.broadcast_to(np.asarray(config.pad_size if pad_size is None else pad_size, float), (n_sensors, 2))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    vmax = max(float(depth.max()) * 1e3, config.contact_threshold * 1e3, 1e-3)
    fig, axes = plt.subplots(n_sensors, 3, figsize=(10.5, 3.0 * n_sensors), squeeze=False)
    for s, finger in enumerate(finger_names):
        w, h = sizes[s] * 1e3
        extent = (-w / 2, w / 2, -h / 2, h / 2)
        ax_depth, ax_contact, ax_rgb = axes[s]
        image = ax_depth.imshow(depth[s] * 1e3, cmap="viridis", vmin=0, vmax=vmax, extent=extent)
        fig.colorbar(image, ax=ax_depth, label="depth (mm)", fraction=0.046, pad=0.04)
        ax_contact.imshow(frame.contact[s], cmap="gray", vmin=0, vmax=1, extent=extent)
        if frame.in_contact[s]:
            ax_contact.plot(*(frame.centroid[s] * 1e3), marker="+", color="red", markersize=12)
        ax_rgb.imshow(to_rgb(depth[s], config, pad_size=sizes[s]), extent=extent)
        ax_depth.set_title(f"{finger}: depth, peak {depth[s].max() * 1e3:.2f} mm")
        ax_contact.set_title(f"contact > {config.contact_threshold * 1e3:.1f} mm, F = {frame.force[s]:.2f} N")
        ax_rgb.set_title("GelSight-like proxy")
        for ax in axes[s]:
            ax.set_xlabel("x (mm)")
            ax.set_ylabel("y (mm)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
