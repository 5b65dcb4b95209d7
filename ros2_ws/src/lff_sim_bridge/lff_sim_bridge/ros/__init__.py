"""rclpy adapters of lff_sim_bridge's library (the only part besides ``nodes`` that imports
rclpy): :mod:`.grasp_client`, the grasp episode of :mod:`lff_sim_bridge.grasping` over DDS."""
