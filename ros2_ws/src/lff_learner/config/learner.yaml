# Parameters of `ros2 run lff_learner learner` (node learner), at their
# defaults. Generated from the node's parameter table by tools/param_files.py.
#   ros2 run lff_learner learner --ros-args --params-file $(ros2 pkg prefix lff_learner)/share/lff_learner/config/learner.yaml
# An empty list means "the default" that the description gives.
/**:
  ros__parameters:
    # joint names, the order of state and command vectors; empty: the first demonstration bag's
    # DemoInfo.joints
    joints: []
    # velocity policy (one of: dmm, mean, balanced, power)
    method: dmm
    # sensor_msgs/JointState input (sensor-data QoS)
    state_topic: /joint_states
    # std_msgs/Float64MultiArray velocity output, `joints` order [rad/s]
    command_topic: /velocity_controller/commands
    # smallest number of Gaussian components tried by BIC
    k_min: 1
    # largest number of Gaussian components tried by BIC
    k_max: 8
    # K-means/EM restarts per K
    restarts: 5
    # covariance floor of every component, a fraction of each standardised dimension's variance; 0:
    # the method's default (dmm and power 0.2, mean and balanced 1e-6,
    # lff_learner.model.DEFAULT_REG_COVAR)
    reg_covar: 0.0
    # the velocity floor: fixed (reg_covar) or, beyond the papers, demonstrations (at least the
    # variance between the demonstrations' velocities in the same state) (one of: fixed,
    # demonstrations)
    floor_from: fixed
    # what a trajectory's point weighs in fits and updates: time (one point per time step, the
    # papers) or, beyond the papers, path (the length of its step: a slow attempt weighs no more
    # than a fast one over the same path) (one of: time, path)
    point_weights: time
    # seed of fits, updates and the DMM's random first steps
    seed: 0
    # maximum donut width lambda* [conditional standard deviations]
    lambda_max: 3.0
    # norm of the conditional variance behind the exploration eps (one of: max_eig, frobenius,
    # trace)
    exploration_norm: max_eig
    # DMM maximiser: bfgs (with Start Check and Multi-way search, [MRM13]) or gradient (plain
    # gradient ascent, [GB12]) (one of: bfgs, gradient)
    optimizer: bfgs
    # first velocity of a trajectory: random (a draw from the DMM itself, [GB12] Algorithm 1) or
    # mean (the GMR mean, [GB11]) (one of: mean, random)
    first_step: random
    # when Multi-way search runs (one of: first, always, never)
    multiway: first
    # Balanced Mean mixing ratio (weight of the first class, classes sorted)
    alpha: 0.5
    # PoWER: the attempts (demonstrations and trials) with the highest reward whose parameters are
    # averaged ([GB12] Eq. 18, the importance sampling of [KP08])
    power_best: 10
    # PoWER: the smallest exploration standard deviation of each parameter (velocity mean, slope)
    # [standardised units]
    power_sigma_floor: 0.1
    # samples slower than this at a demonstration's start and end are rest, trimmed before fitting
    # [rad/s]
    rest_speed: 0.05
    # moving-average window applied to positions before differencing [s]
    smoothing: 0.0
    # demonstration bags fitted at start-up (unless a checkpoint is resumed)
    demo_bags: []
    # fit at start-up weighting each point by its demonstration's reward ([GB12] Sect. 4.3)
    reward_weighted: false
    # robot whose model file gives the joints' position and velocity limits (wam, ur5, baxter, nao);
    # empty: the first demonstration's DemoInfo.robot
    robot: ""
    # velocity limits of the joints, `joints` order, for a robot without a model here; empty: the
    # robot model's [rad/s]
    velocity_limits: []
    # how far a state may leave the demonstrated range of a joint before a trial ends (left_region)
    # or a query is refused, as a fraction of that range (at least 0.05 rad)
    region_margin: 0.5
    # checkpoint directory: every fit and update is saved here; the newest is resumed at start-up;
    # empty: no checkpoints
    model_dir: ~/.ros/lff_learner/models
    # publish one command per joint state while a trial is active
    stream: true
    # a trial's stream ends once the commanded speed stays below this (after having been faster than
    # twice this) [rad/s]
    min_speed: 0.05
    # ... for this long; the stream also ends 1.5 x the longest demonstration after its first
    # command ([GB11]) [s]
    settle_time: 0.2
    # end a trial's stream by the min_speed / settle_time / 1.5 x rule; false: stream until
    # ~/stop_trial (an outside controller decides)
    auto_stop: true
    # SCHED_FIFO priority of the stream's thread and of the middleware's threads that receive its
    # states, so a state is answered ahead of every normal-priority thread on the machine (needs
    # CAP_SYS_NICE or an rtprio limit; refused: a warning and normal priority); 0: normal priority
    stream_priority: 0
