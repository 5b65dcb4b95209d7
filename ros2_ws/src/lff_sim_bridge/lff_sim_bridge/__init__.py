"""MuJoCo simulation of the project's robots and task scenes.

The library modules (everything outside ``lff_sim_bridge.nodes``) never import rclpy, so
experiments can run thousands of trials in-process without ROS.
"""
