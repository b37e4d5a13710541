"""Headless still images of scenes with ``mujoco.Renderer`` (EGL, else OSMesa)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from dexfactory.errors import DexfactoryError

# Views as (azimuth, elevation) in degrees.
DEFAULT_VIEWS = ((150.0, -25.0), (60.0, -20.0), (90.0, -80.0))


def _ensure_gl() -> None:
    # MuJoCo picks its GL backend at import; headless machines need EGL or OSMesa, not GLFW.
    os.environ.setdefault("MUJOCO_GL", "egl")
    if os.environ["MUJOCO_GL"] == "egl":
        os.environ.setdefault("PYOPENGL_PLATFORM", "egl")


def render_views(model, data, *, lookat=(0.0, 0.0, 0.0), distance=0.4, views=DEFAULT_VIEWS, size=(480, 480)) -> np.ndarray:
    """Render ``data`` from several orbit views and return them side by side, (H, W*k, 3) uint8."""
    _ensure_gl()
    import mujoco

    try:
        renderer = mujoco.Renderer(model, size[0], size[1])
    except Exception as exc:  # no GL context on this machine
        raise DexfactoryError(
            f"cannot render headless ({exc}); install EGL or OSMesa (apt-get install libegl1 or "
            "libosmesa6) and set MUJOCO_GL=egl or MUJOCO_GL=osmesa"
        ) from exc
    # A bright headlight so models without lights of their own (bare hand files) are visible.
    model.vis.headlight.ambient[:] = 0.35
    model.vis.headlight.diffuse[:] = 0.65
    opt = mujoco.MjvOption()
    opt.geomgroup[:] = [1, 1, 1, 0, 0, 0]  # visuals; colliders (group 3) hidden
    images = []
    with renderer:
        for azimuth, elevation in views:
            cam = mujoco.MjvCamera()
            cam.lookat[:] = lookat
            cam.distance = distance
            cam.azimuth = azimuth
            cam.elevation = elevation
            renderer.update_scene(data, cam, opt)
            images.append(renderer.render())
    return np.concatenate(images, axis=1)


def save_png(image: np.ndarray, path: str | Path) -> Path:
    """Write an RGB image atomically (temporary name, then rename)."""
    from PIL import Image

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.png")
    Image.fromarray(image).save(tmp)
    tmp.replace(path)
    return path
