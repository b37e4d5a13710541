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


def model_framing(model, data, groups=(0, 1, 2), margin: float = 1.0) -> tuple[np.ndarray, float]:
    """A camera target and distance that fit the model's extent in view from any orbit angle.

    The extent is the bounding box of every geom's bounding sphere (``geom_rbound``) in
    ``groups`` at the posed ``data``; the distance puts that box's bounding sphere inside the
    vertical field of view (``model.vis.global_.fovy``).

    Args:
      model: the compiled model.
      data: its data, after ``mj_forward`` / ``mj_kinematics``.
      groups: the geom groups drawn.
      margin: distance factor beyond a tight fit.

    Returns:
      ``(lookat (3,), distance in m)``.
    """
    keep = [g for g in range(model.ngeom) if model.geom_group[g] in groups and model.geom_rbound[g] > 0]
    if not keep:
        return np.zeros(3), 0.4
    centre, r = data.geom_xpos[keep], model.geom_rbound[keep][:, None]
    lo, hi = (centre - r).min(axis=0), (centre + r).max(axis=0)
    radius = 0.5 * float(np.linalg.norm(hi - lo))
    half_fov = np.radians(float(model.vis.global_.fovy)) / 2
    return 0.5 * (lo + hi), margin * radius / np.sin(half_fov)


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
