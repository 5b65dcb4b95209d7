"""Learning from failed demonstrations.

The library modules (everything outside ``lff_learner.nodes``) are plain Python and never import
rclpy: they can be used from a notebook or a script without ROS.
"""
