# Parameters of `ros2 run lff_learner pets` (node pets), at their
# defaults. Generated from the node's parameter table by tools/param_files.py.
#   ros2 run lff_learner pets --ros-args --params-file $(ros2 pkg prefix lff_learner)/share/lff_learner/config/pets.yaml
# An empty list means "the default" that the description gives.
/**:
  ros__parameters:
    # the reward's reference: PC-GMM + GMR of both kinds of demonstrations, of the successful ones
    # only, or none (the hole's position) ([HDM20] Sect. IV) (one of: success_failure, success_only,
    # no_demo)
    condition: success_failure
    # the teaching-device demonstration bags (not needed for no_demo)
    demo_bags: []
    # the session's seed (PC-GMM, ensemble, planner, exploration)
    seed: 1
    # learning episodes ([HDM20]: 10)
    episodes: 10
    # exploration episodes with random actions first
    random_episodes: 1
    # plans per episode (10 s at 5 Hz)
    steps: 50
    # plans per second ([HDM20]: 5 Hz) [Hz]
    control_rate: 5.0
    # the sim's control rate: one joint-velocity command per state [Hz]
    servo_rate: 100.0
    # largest flange velocity per axis [mm/s]
    action_bound: 20.0
    # x-y distance beyond which Eq. 15 penalises u_z [mm]
    eps: 2.0
    # ensemble training passes per episode
    epochs: 50
    # Gibbs sweeps of the PC-GMM
    pcgmm_sweeps: 30
    # the protective stop: an episode ends when the tool force estimated from the joint efforts
    # exceeds this (a UR5's default safety limit) [N]
    force_limit: 150.0
    # what the reference and the reward follow: the tip's position, or the device's pose (tip and
    # peg top) (one of: tip, pose)
    reference: tip
    # CEM candidates I
    candidates: 300
    # CEM iterations L
    iterations: 5
    # CEM elites J
    elites: 100
    # planning horizon H
    horizon: 3
    # the sim bridge node's name
    sim_node: sim_bridge
    # joint states in
    state_topic: /joint_states
    # the tracked tip pose in
    pose_topic: /lff/tracked_pose
    # joint velocities out
    command_topic: /velocity_controller/commands
