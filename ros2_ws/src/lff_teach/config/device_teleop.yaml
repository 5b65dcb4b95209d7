# Parameters of `ros2 run lff_teach device_teleop` (node device_teleop), at their
# defaults. Generated from the node's parameter table by tools/param_files.py.
#   ros2 run lff_teach device_teleop --ros-args --params-file $(ros2 pkg prefix lff_teach)/share/lff_teach/config/device_teleop.yaml
# An empty list means "the default" that the description gives.
/**:
  ros__parameters:
    # what the scripted person aims at (one of: success, overshoot_+x, overshoot_-x, overshoot_+y,
    # overshoot_-y)
    kind: success
    # the first demonstration's person seed
    seed: 0
    # demonstrations, one per seed from seed on
    count: 1
    # the sim bridge node's name (task peg_in_hole_teach, lockstep)
    sim_node: sim_bridge
    # the sim's tracked pose of the device tip (geometry_msgs/PoseStamped): the person's eyes
    pose_topic: /lff/tracked_pose
    # the sim's mocap_topic: the hand's pose (geometry_msgs/PoseStamped, frame_id hand) once per
    # state
    mocap_topic: /lff/mocap
    # the sim's lff_msgs/TrialOutcome
    outcome_topic: /lff/trial_outcome
    # teach node to record with (device mode, its pose_topic the sim's tracked pose)
    teach_node: teach
    # the sim's control rate (its `rate` parameter) [Hz]
    rate: 100.0
    # the teach node's sample_rate: the poses each take must hold [Hz]
    sample_rate: 5.0
    # wall time for each wait (a state, a service, the verdict) [s]
    timeout: 10.0
