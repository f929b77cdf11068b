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


#: sand colours (light, dark) of the rendered grains, RGBA
SAND_RGBA = (np.array([0.86, 0.76, 0.55, 1.0]), np.array([0.62, 0.52, 0.36, 1.0]))


def add_spheres(scene: mujoco.MjvScene, pos: np.ndarray, radius: np.ndarray,
                shade: np.ndarray | None = None) -> int:
    """Append spheres (world frame) to an updated scene as decor geoms; returns how many fit.

    ``shade`` in [0, 1] blends the two :data:`SAND_RGBA` colours (e.g. by depth)."""
    free = scene.maxgeom - scene.ngeom
    n = min(len(pos), free)
    eye = np.eye(3).ravel()
    size = np.zeros(3)
    for k in range(n):
        size[0] = radius[k]
        a = 0.5 if shade is None else float(shade[k])
        rgba = (1.0 - a) * SAND_RGBA[0] + a * SAND_RGBA[1]
        mujoco.mjv_initGeom(scene.geoms[scene.ngeom], int(mujoco.mjtGeom.mjGEOM_SPHERE), size,
                            pos[k], eye, rgba.astype(np.float32))
        scene.ngeom += 1
    return n


def render_rgb(model: mujoco.MjModel, data: mujoco.MjData, width: int = 960, height: int = 720,
               camera: str | int | mujoco.MjvCamera | None = None,
               spheres: tuple[np.ndarray, np.ndarray, np.ndarray | None] | None = None,
               show_floor: bool = True) -> np.ndarray:
    """An ``(height, width, 3)`` uint8 image of the current state (default: :func:`palm_camera`).

    ``spheres`` = (positions (N, 3) in the world frame, radii, shade or None) adds particles
    (a DEM bed) to the scene."""
    max_geom = 10000 if spheres is None else len(spheres[0]) + 2000
    try:
        renderer = mujoco.Renderer(model, height=height, width=width, max_geom=max_geom)
    except Exception as exc:  # no OpenGL context: say what to install
        raise RuntimeError(
            "offscreen rendering needs OpenGL: set MUJOCO_GL=egl (Debian: libegl1 libegl-mesa0) "
            f"or MUJOCO_GL=osmesa (Debian: libosmesa6); MuJoCo said: {exc}") from exc
    try:
        opt = mujoco.MjvOption()
        opt.geomgroup[:] = 0
        opt.geomgroup[0] = 1 if show_floor else 0  # world/floor
        opt.geomgroup[2] = 1  # visual geoms, not collision
        cam = palm_camera(model, data) if camera is None else camera
        renderer.update_scene(data, camera=cam, scene_option=opt)
        if spheres is not None:
            add_spheres(renderer.scene, *spheres)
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


def section_camera(model: mujoco.MjModel, data: mujoco.MjData, distance: float = 0.55,
                   elevation: float = -12.0) -> mujoco.MjvCamera:
    """A free camera looking along +y at the palm: the view of :func:`bed_section`."""
    return palm_camera(model, data, distance=distance, azimuth=90.0, elevation=elevation)


def bed_section(ground, model: mujoco.MjModel, data: mujoco.MjData, depth_shade: float = 0.1):
    """The bed's grains behind the vertical plane through the palm (world y >= palm y), as
    ``spheres`` for :func:`render_rgb`, darker with depth below the surface."""
    pos, rad = ground.particles_world()
    palm = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "palm")
    keep = pos[:, 1] >= data.xpos[palm][1]
    pos, rad = pos[keep], rad[keep]
    top = float((pos[:, 2] + rad).max()) if len(pos) else 0.0
    shade = np.clip((top - pos[:, 2]) / depth_shade, 0.0, 1.0)
    return pos, rad, shade
