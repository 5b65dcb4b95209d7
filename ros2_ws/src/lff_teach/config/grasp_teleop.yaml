# Parameters of `ros2 run lff_teach grasp_teleop` (node grasp_teleop), at their
# defaults. Generated from the node's parameter table by tools/param_files.py.
#   ros2 run lff_teach grasp_teleop --ros-args --params-file $(ros2 pkg prefix lff_teach)/share/lff_teach/config/grasp_teleop.yaml
# An empty list means "the default" that the description gives.
/**:
  ros__parameters:
    # the grasp task's object (one of: cuboid, mug)
    object: cuboid
    # the first demonstration's operator seed
    seed: 0
    # demonstrations, one per seed from seed on
    count: 1
    # the sim bridge node's name
    sim_node: sim_bridge
    # the sim's sensor_msgs/JointState
    state_topic: /joint_states
    # std_msgs/Float64MultiArray joint velocities to the sim
    command_topic: /velocity_controller/commands
    # the sim's lff_msgs/TrialOutcome
    outcome_topic: /lff/trial_outcome
    # teach node to record with (its state_topic ~/joint_states of this node, its action_topic
    # /lff/grasp_action)
    teach_node: teach
    # the sim's control rate (its `rate` parameter) [Hz]
    rate: 100.0
    # wall time for each wait (a state, a service) [s]
    timeout: 10.0
