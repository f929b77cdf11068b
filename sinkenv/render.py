"""Offscreen images of the gripper (MuJoCo's Renderer; ``MUJOCO_GL=egl`` or ``osmesa``)."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np


def palm_camera(model: mujoco.MjModel, data: mujoco.MjData, distance: float = 0.42,
                azimuth: float = 120.0, elevation: float = -18.0) -> mujoco.MjvCamera:
    """A free camera looking at the palm from the side, across the slope (x is downhill-uphill)."""
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    palm = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "palm")
    cam.lookat[:] = data.xpos[palm] - np.array([0.0, 0.0, 0.03])
    cam.distance, cam.azimuth, cam.elevation = distance, azimuth, elevation
    return cam


def render_rgb(model: mujoco.MjModel, data: mujoco.MjData, width: int = 960, height: int = 720,
               camera: str | int | mujoco.MjvCamera | None = None) -> np.ndarray:
    """An ``(height, width, 3)`` uint8 image of the current state (default: :func:`palm_camera`)."""
    try:
        renderer = mujoco.Renderer(model, height=height, width=width)
    except Exception as exc:  # no OpenGL context: say what to install
        raise RuntimeError(
            "offscreen rendering needs OpenGL: set MUJOCO_GL=egl (Debian: libegl1 libegl-mesa0) "
            f"or MUJOCO_GL=osmesa (Debian: libosmesa6); MuJoCo said: {exc}") from exc
    try:
        opt = mujoco.MjvOption()
        opt.geomgroup[:] = 0
        opt.geomgroup[0] = opt.geomgroup[2] = 1  # world/floor and visual geoms, not collision
        cam = palm_camera(model, data) if camera is None else camera
        renderer.update_scene(data, camera=cam, scene_option=opt)
        return renderer.render().copy()
    finally:
        renderer.close()


def save_png(image: np.ndarray, path: str | Path) -> Path:
    """Write an RGB image as PNG (matplotlib's writer; no extra dependency)."""
    import matplotlib.image

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    matplotlib.image.imsave(path, image)
    return path
