# Parameters of `ros2 run lff_learner grasp_policy` (node grasp_policy), at their
# defaults. Generated from the node's parameter table by tools/param_files.py.
#   ros2 run lff_learner grasp_policy --ros-args --params-file $(ros2 pkg prefix lff_learner)/share/lff_learner/config/grasp_policy.yaml
# An empty list means "the default" that the description gives.
/**:
  ros__parameters:
    # the learnt policy file (lff_learner.irl.agent.SavedPolicy, what the grasp_irl training or
    # `make demo --method birlf` saves); required
    policy: ""
    # the grasp task's object (one of: cuboid, mug)
    object: cuboid
    # grasp episodes to run
    episodes: 5
    # the sim bridge node's name
    sim_node: sim_bridge
    # the sim's sensor_msgs/JointState
    state_topic: /joint_states
    # std_msgs/Float64MultiArray joint velocities, the task's controlled joints
    command_topic: /velocity_controller/commands
    # the sim's lff_msgs/TrialOutcome
    outcome_topic: /lff/trial_outcome
    # the sim's control rate (its `rate` parameter) [Hz]
    rate: 100.0
    # wall time for each wait (a state, a service) [s]
    timeout: 10.0
