# Parameters of the learner node (`ros2 run lff_learner learner --ros-args --params-file
# $(ros2 pkg prefix lff_learner)/share/lff_learner/config/learner.yaml`), set to their defaults.
# Each is described in lff_learner/nodes/learner.py (PARAMETERS) and `ros2 param describe`.
learner:
  ros__parameters:
    # joints: [wam/shoulder_pitch_joint]   # empty (default): the first bag's DemoInfo.joints
    method: dmm                  # dmm | mean | balanced
    state_topic: /joint_states
    command_topic: /velocity_controller/commands
    k_min: 1
    k_max: 8
    restarts: 5
    reg_covar: 0.0               # covariance floor (fraction of each standardised variance); 0: dmm 0.2, mean/balanced 1e-6
    seed: 0
    lambda_max: 3.0              # maximum donut width [conditional standard deviations]
    exploration_norm: max_eig    # max_eig | frobenius | trace
    optimizer: bfgs              # bfgs (Start Check + Multi-way search) | gradient
    first_step: random           # random (000) | mean (001)
    multiway: first              # first | always | never
    alpha: 0.5                   # Balanced Mean mixing ratio
    rest_speed: 0.05             # [rad/s] rest trimmed at the start and end of demonstrations
    smoothing: 0.0               # [s] moving average before differencing
    # demo_bags: [bags/flipup/too_little, bags/flipup/too_much]   # fitted at start-up
    reward_weighted: false
    model_dir: ~/.ros/lff_learner/models
    stream: true
    min_speed: 0.05              # [rad/s] a trial's stream ends once the command stays slower ...
    settle_time: 0.2             # [s] ... for this long, or at 1.5 x the longest demonstration
    auto_stop: true              # false: stream until ~/stop_trial
