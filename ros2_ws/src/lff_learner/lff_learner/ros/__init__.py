"""The learning library's adapters to ROS: the session runner's DDS learner, world and labeller
(:mod:`~lff_learner.ros.session_io`) and a person's labelling client
(:mod:`~lff_learner.ros.labels`). The executables are in :mod:`lff_learner.nodes`."""
