"""ROS 2 nodes of lff_sim_bridge: thin translations between ROS interfaces and the library."""
