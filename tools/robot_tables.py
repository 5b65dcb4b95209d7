#!/usr/bin/env python3
"""Print docs/robots.md: every robot model's joints, limits and home pose, read from its MJCF.

    python tools/robot_tables.py > docs/robots.md
"""
from __future__ import annotations

from lff_sim_bridge.robot import ROBOT_NAMES, load_robot

SOURCES = {
    "wam": ("Barrett WAM, 7 DOF", "the URDF chain of jhu-lcsr/barrett_model and the DH "
            "parameters of the WAM user manual"),
    "ur5": ("Universal Robots UR5, 6 DOF", "ros-industrial universal_robot, ur_description "
            "config/ur5"),
    "baxter": ("Rethink Robotics Baxter, two 7-DOF arms and a head pan joint",
               "RethinkRobotics baxter_common, baxter_description"),
    "nao": ("Aldebaran NAO H25 V4, 25 DOF (RHipYawPitch mimics LHipYawPitch)",
            "ros-naoqi nao_robot, nao_description naoV40 URDF"),
    "putter": ("a putter on two driven joints (aim, swing), the mini-golf striker",
               "this project: no real robot; [GB12] Sect. 7 used a simulated arm, the study "
               "needs only a strike of a given speed and direction (the lff_sim_bridge README, "
               "\"Mini-golf\")"),
}

HEADER = """# The robot models

The robots are MJCF files in `ros2_ws/src/lff_sim_bridge/models/`, written for this project
from the robots' published kinematics (the public ROS descriptions and manufacturers' manuals
named below; the golf putter is the project's own) with primitive geoms: no meshes, nothing downloaded at run time. Joint names are
the robots' ROS joint names, so a bag recorded here lines up with what a real driver publishes.

The limits below are what the model files hold, read by `lff_sim_bridge.robot.load_robot`:
the simulation clips commands to them, and the learner takes a model's limits from the same
file, so no command it sends exceeds them. Units: rad, rad/s, N m (the grippers' finger joints: m, m/s, N). This page is generated from
the model files (`python tools/robot_tables.py > docs/robots.md`).
"""


def main() -> None:
    print(HEADER)
    for name in ROBOT_NAMES:
        robot = load_robot(name)
        title, source = SOURCES[name]
        print(f"## `{name}`: {title}\n\nFrom {source}.\n")
        print("| joint | lower | upper | velocity | effort | home |")
        print("|---|---|---|---|---|---|")
        for i, joint in enumerate(robot.joint_names):
            mimic = f" (mimics {robot.mimic[joint]})" if joint in robot.mimic else ""
            print(f"| `{joint}`{mimic} | {robot.lower[i]:.4g} | {robot.upper[i]:.4g} | "
                  f"{robot.velocity_limit[i]:.4g} | {robot.effort_limit[i]:.4g} | "
                  f"{robot.home[i]:.4g} |")
        print()


if __name__ == "__main__":
    main()
