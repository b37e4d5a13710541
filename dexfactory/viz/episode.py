"""An episode as a multi-panel MP4: every camera, the tactile maps, and joint angles over time with a cursor.

The joint plot is drawn once with matplotlib; each frame copies it and draws the cursor, so a
video costs one plot plus one composite per step.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dexfactory.data.episodes import SIDECAR_NAME, LoadedEpisode, read_episode, read_sidecar
from dexfactory.errors import DataError

CAMERA_HEIGHT = 240
TACTILE_HEIGHT = 96
PLOT_HEIGHT = 240
HEADER = 28
BACKGROUND = (24, 24, 28)


def _fit_height(img: np.ndarray, h: int, *, nearest: bool = False) -> np.ndarray:
    from PIL import Image  # noqa: PLC0415

    w = max(1, round(img.shape[1] * h / img.shape[0]))
    return np.asarray(Image.fromarray(img).resize((w, h), Image.NEAREST if nearest else Image.BILINEAR))


def _joint_plot(ep: LoadedEpisode, width: int, joint_names, radians: np.ndarray | None):
    """The joint-angle plot as an (H, W, 3) image, and the pixel columns of the first and last step."""
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    y = radians if radians is not None else ep.joint_positions
    t = ep.timestamps - ep.timestamps[0]
    dpi = 100
    fig = plt.figure(figsize=(width / dpi, PLOT_HEIGHT / dpi), dpi=dpi, facecolor=np.array(BACKGROUND) / 255)
    ax = fig.add_axes([0.09, 0.2, 0.70, 0.72], facecolor=np.array(BACKGROUND) / 255 * 1.4)
    cmap = plt.get_cmap("tab20")
    for j in range(y.shape[1]):
        ax.plot(t, y[:, j], color=cmap(j % 20), lw=1.2, label=joint_names[j] if joint_names else f"j{j}")
    ax.set_xlim(t[0], t[-1] if t[-1] > t[0] else t[0] + 1)
    ax.set_xlabel("time (s)", color="0.85", fontsize=8)
    ax.set_ylabel("joint angle (rad)" if radians is not None else "joint (normalised)", color="0.85", fontsize=8)
    ax.tick_params(colors="0.85", labelsize=7)
    for s in ax.spines.values():
        s.set_color("0.5")
    ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=6, ncol=2, frameon=False, labelcolor="0.85",
              handlelength=1.0, columnspacing=0.6)
    fig.canvas.draw()
    img = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    x0, x1 = ax.transData.transform([[t[0], 0], [ax.get_xlim()[1], 0]])[:, 0]
    bbox = ax.get_window_extent()
    y_top, y_bot = img.shape[0] - int(bbox.y1), img.shape[0] - int(bbox.y0)
    plt.close(fig)
    return img, (x0, x1, t), (y_top, y_bot)


def _label(img: np.ndarray, text: str, xy=(6, 6)) -> np.ndarray:
    from PIL import Image, ImageDraw  # noqa: PLC0415

    im = Image.fromarray(img)
    ImageDraw.Draw(im).text(xy, text, fill=(235, 235, 235))
    return np.asarray(im)


def _row(panels: list[np.ndarray], width: int, height: int) -> np.ndarray:
    row = np.empty((height, width, 3), np.uint8)
    row[:] = BACKGROUND
    x = 0
    for p in panels:
        w = min(p.shape[1], width - x)
        row[: p.shape[0], x: x + w] = p[:, :w]
        x += w + 4
    return row


def _tactile_colour(maps: np.ndarray) -> np.ndarray:
    """Colour a finger's (T, h, w) uint8 maps, scaled to the episode's peak so light contacts show."""
    import matplotlib  # noqa: PLC0415

    lut = (np.asarray(matplotlib.colormaps["inferno"](np.linspace(0, 1, 256)))[:, :3] * 255).astype(np.uint8)
    peak = max(int(maps.max()), 1)
    return lut[(maps.astype(np.uint16) * 255 // peak).astype(np.uint8)]


def _depth_colour(depth: np.ndarray) -> np.ndarray:
    """Colour (T, H, W) uint16 mm depth maps (0 = no reading, drawn black), near = bright."""
    import matplotlib  # noqa: PLC0415

    lut = (np.asarray(matplotlib.colormaps["viridis"](np.linspace(0, 1, 256)))[:, :3] * 255).astype(np.uint8)
    valid = depth > 0
    lo, hi = (float(depth[valid].min()), float(depth[valid].max())) if valid.any() else (0.0, 1.0)
    idx = np.clip(255 * (hi - depth.astype(np.float64)) / max(hi - lo, 1.0), 0, 255).astype(np.uint8)
    out = lut[idx]
    out[~valid] = 0
    return out


def episode_frames(ep: LoadedEpisode, *, joint_names=None, radians: np.ndarray | None = None):
    """Yield the composite frames (H, W, 3) uint8 of an episode, one per step.

    Args:
        ep: the episode (``read_episode``).
        joint_names: labels of the joint curves.
        radians: joint positions in radians to plot (default: the stored normalised values).
    """
    T = len(ep.timestamps)
    cams = {c: ep.images[c] for c in sorted(ep.images)}
    for c in sorted(getattr(ep, "depth", {}) or {}):  # depth beside RGB, coloured over the episode's range
        cams[f"{c} depth"] = _depth_colour(ep.depth[c])
    cam_w = sum(round(v.shape[2] * CAMERA_HEIGHT / v.shape[1]) + 4 for v in cams.values())
    fingers = sorted(ep.tactile)
    tac_w = sum(round(ep.tactile[f].shape[2] * TACTILE_HEIGHT / ep.tactile[f].shape[1]) + 4 for f in fingers)
    width = max(640, cam_w, tac_w)
    width += width % 2
    plot, (x0, x1, t), (y_top, y_bot) = _joint_plot(ep, width, joint_names, radians)
    meta = ep.metadata
    title = (f"{ep.path.name}  {meta.get('source', '?')}  type {meta.get('grasp_type', '?')} "
             f"{meta.get('grasp_name', '')}  {meta.get('object_id', '?')}  success={meta.get('success', '?')}")
    phases = ep.extras.get("phase")
    phase_names = meta.get("phases")
    tac_colour = {f: _tactile_colour(ep.tactile[f]) for f in fingers}
    span = (t[-1] - t[0]) or 1.0
    for i in range(T):
        header = np.empty((HEADER, width, 3), np.uint8)
        header[:] = BACKGROUND
        phase = ""
        if phases is not None and i < len(phases):
            p = phases[i]
            p = p.decode() if isinstance(p, bytes) else p
            if phase_names and np.issubdtype(np.asarray(p).dtype, np.integer) and 0 <= int(p) < len(phase_names):
                p = phase_names[int(p)]
            phase = f"  phase {p}"
        header = _label(header, f"{title}   t = {t[i]:5.2f} s  step {i + 1}/{T}{phase}", (8, 8))
        rows = [header]
        if cams:
            rows.append(_row([_label(_fit_height(v[i], CAMERA_HEIGHT), c) for c, v in cams.items()], width, CAMERA_HEIGHT))
        if fingers:
            rows.append(_row([_label(_fit_height(tac_colour[f][i], TACTILE_HEIGHT, nearest=True), f"tactile {f} (peak {int(ep.tactile[f].max())})")
                              for f in fingers], width, TACTILE_HEIGHT))
        frame_plot = plot.copy()
        x = int(round(x0 + (x1 - x0) * (t[i] - t[0]) / span))
        frame_plot[y_top:y_bot, max(0, x - 1): x + 1] = (255, 80, 80)
        rows.append(frame_plot)
        frame = np.concatenate(rows, axis=0)
        if frame.shape[0] % 2:
            frame = np.concatenate([frame, frame[-1:]], axis=0)
        yield frame


def write_episode_video(path: str | Path, out: str | Path, *, fps: int | None = None) -> dict:
    """Render an episode file as a multi-panel MP4.

    Args:
        path: an episode HDF5 file.
        out: the MP4 to write (written under a temporary name, renamed when complete).
        fps: frames per second (default: the episode's control rate, so the video plays in real time).

    Returns:
        The video info (``frames``, ``video.width``, ``video.height``, ``video.fps``, ...).
    """
    from dexfactory.data.export.video import encode_mp4  # noqa: PLC0415

    path, out = Path(path), Path(out)
    ep = read_episode(path)
    if len(ep.timestamps) == 0:
        raise DataError(f"{path}: episode has no steps to render")
    joint_names, radians = None, None
    if (path.parent / SIDECAR_NAME).exists():
        bounds = read_sidecar(path.parent)
        joint_names, radians = list(bounds.joint_names), bounds.denormalize(ep.joint_positions)
    if fps is None:
        dt = np.median(np.diff(ep.timestamps)) if len(ep.timestamps) > 1 else 0.05
        fps = max(1, round(1.0 / dt))
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".partial.mp4")
    try:
        info = encode_mp4(episode_frames(ep, joint_names=joint_names, radians=radians), tmp, fps, crf=20)
        tmp.replace(out)
    finally:
        tmp.unlink(missing_ok=True)
    return info
