"""ROS 2 nodes of lff_teach: thin translations between ROS interfaces and the library."""
