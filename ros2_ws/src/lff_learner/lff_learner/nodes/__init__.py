"""ROS 2 nodes of lff_learner: thin translations between ROS interfaces and the library."""
