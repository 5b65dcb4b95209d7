#!/usr/bin/env python3
"""Offscreen PNG renderings of the robots and the task scenes, for the README.

Usage (from the repository root, after ``source env.sh``; needs Debian's libosmesa6)::

    python ros2_ws/src/lff_sim_bridge/tools/render.py                  # all four robots
    python ros2_ws/src/lff_sim_bridge/tools/render.py wam --task flipup
    python ros2_ws/src/lff_sim_bridge/tools/render.py --task golf_wavy --azimuth 20 --elevation -30

Writes ``docs/images/robot_<name>.png`` and ``docs/images/task_<name>.png``: the start pose of a
fresh Simulation (seed 0), seen from the front left by a camera framing every geom but the
floor.
"""
from __future__ import annotations

import argparse
import os
from pathlib import Path

# Before mujoco is imported: OSMesa renders without a display.
os.environ.setdefault("MUJOCO_GL", "osmesa")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from PIL import Image  # noqa: E402

from lff_sim_bridge.robot import ROBOT_NAMES  # noqa: E402
from lff_sim_bridge.sim import Simulation  # noqa: E402
from lff_sim_bridge.task import get_task  # noqa: E402

REPO = Path(__file__).resolve().parents[4]
AZIMUTH, ELEVATION = 150.0, -20.0  # [deg]: from the front right, a little above
MARGIN = 1.05  # free space around the framed geoms (ratio of the camera distance)


def framing_camera(model: mujoco.MjModel, data: mujoco.MjData, aspect: float,
                   azimuth: float = AZIMUTH, elevation: float = ELEVATION) -> mujoco.MjvCamera:
    """A free camera at ``azimuth`` / ``elevation`` [deg] whose view holds every geom's
    bounding sphere.

    Parameters
    ----------
    model, data : the scene in its current state
    aspect : image width / height
    azimuth, elevation : the view direction [deg] (MuJoCo's free camera angles)

    Planes (the floor) are left out, their extent being unbounded.
    """
    solid = model.geom_type != mujoco.mjtGeom.mjGEOM_PLANE
    centres, radii = data.geom_xpos[solid], model.geom_rbound[solid][:, None]
    low, high = (centres - radii).min(axis=0), (centres + radii).max(axis=0)
    lookat = 0.5 * (low + high)
    az, el = np.deg2rad(azimuth), np.deg2rad(elevation)
    forward = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    offsets, radii = centres - lookat, radii[:, 0]
    tan_v = np.tan(np.deg2rad(model.vis.global_.fovy) / 2)
    # A geom's bounding sphere is in view when its sideways extent fits the field of view at
    # its depth (camera distance + the centre's offset along the view direction).
    distance = np.max(np.maximum((np.abs(offsets @ right) + radii) / (tan_v * aspect),
                                 (np.abs(offsets @ up) + radii) / tan_v) - offsets @ forward)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = lookat
    camera.distance = MARGIN * distance
    camera.azimuth, camera.elevation = azimuth, elevation
    return camera


def render(sim: Simulation, path: Path, width: int, height: int, azimuth: float = AZIMUTH,
           elevation: float = ELEVATION) -> None:
    """Write the Simulation's current state as a PNG."""
    renderer = mujoco.Renderer(sim.model, height, width)
    try:
        renderer.update_scene(sim.data, camera=framing_camera(sim.model, sim.data, width / height,
                                                              azimuth, elevation))
        Image.fromarray(renderer.render()).save(path, optimize=True)
    finally:
        # Closed here: its finaliser at interpreter exit prints a harmless traceback otherwise.
        renderer.close()
    print(f"{path} ({path.stat().st_size / 1024:.0f} kB)")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("robots", nargs="*", choices=[[], *ROBOT_NAMES], metavar="ROBOT",
                        help=f"robots to render ({', '.join(ROBOT_NAMES)}); default: all, "
                             "unless --task is given")
    parser.add_argument("--task", action="append", default=[], help="task scene to render "
                        "(repeatable)")
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "images")
    parser.add_argument("--width", type=int, default=480)
    parser.add_argument("--height", type=int, default=360)
    parser.add_argument("--azimuth", type=float, default=AZIMUTH, help="view direction [deg]")
    parser.add_argument("--elevation", type=float, default=ELEVATION,
                        help="view elevation [deg]")
    args = parser.parse_args(argv)
    robots = args.robots or ([] if args.task else list(ROBOT_NAMES))
    args.out.mkdir(parents=True, exist_ok=True)
    for robot in robots:
        render(Simulation(robot), args.out / f"robot_{robot}.png", args.width, args.height)
    for name in args.task:
        task = get_task(name)
        render(Simulation(task.robot, task), args.out / f"task_{name}.png", args.width,
               args.height, args.azimuth, args.elevation)


if __name__ == "__main__":
    main()
