"""Learning in parameter space ([GB12] Sect. 6-7, math.md §6): one parameter vector theta per
trial, drawn from a MultiDonut built from a person's failed attempts. ROS-free.

- :mod:`.multidonut`: the MultiDonut density ([GB12] Eq. 19);
- :mod:`.sampling`: rejection sampling from it ([GB12] Eq. 20);
- :mod:`.weights`: the "the human improves" weights of the attempts;
- :mod:`.models`: the seven models of [GB12] Sect. 7, from a person's attempts and the robot's
  trials so far;
- :mod:`.attempts`: a player's failed attempts from their bag;
- :mod:`.learner`: the session runner's Learner over one of the models;
- :mod:`.world`: the session runner's World over a platform, in process;
- :mod:`.plotting`: a session's attempts and trials in parameter space.
"""
