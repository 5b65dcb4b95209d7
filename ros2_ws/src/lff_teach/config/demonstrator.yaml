# Parameters of `ros2 run lff_teach demonstrator` (node demonstrator), at their
# defaults. Generated from the node's parameter table by tools/param_files.py.
#   ros2 run lff_teach demonstrator --ros-args --params-file $(ros2 pkg prefix lff_teach)/share/lff_teach/config/demonstrator.yaml
# An empty list means "the default" that the description gives.
/**:
  ros__parameters:
    # task to demonstrate (a scripted 1-D task)
    task: flipup
    # the attempt aimed at: one of the task's failure modes, or success
    kind: too_little
    # seed of this demonstration's variability
    seed: 0
    # relative half-width of the peak-velocity scale
    peak_spread: 0.03
    # relative half-width of the motion's extent
    amplitude_spread: 0.02
    # rest before the motion starts [s]
    onset: 0.2
    # up to this much more rest [s]
    timing_jitter: 0.1
    # RMS tremor of the free joint [rad]
    tremor_amplitude: 0.0005
    # lowest tremor frequency [Hz]
    tremor_low: 8.0
    # highest tremor frequency [Hz]
    tremor_high: 12.0
    # peak velocity aimed at, as a multiple of the task's reference attempt of kind
    aim_scale: 1.0
    # depth of a slowdown on the way (0: none)
    hesitation: 0.0
    # length of the slowdown [s]
    hesitation_time: 0.2
    # natural frequency of the hand's position loop [Hz]
    hand_frequency: 4.0
    # damping ratio of the hand's position loop
    hand_damping_ratio: 0.9
    # the sim bridge node's name
    sim_node: sim_bridge
    # the sim's sensor_msgs/JointState
    state_topic: /joint_states
    # guide torques (sensor_msgs/JointState); empty: /<sim_node>/guide
    guide_topic: ""
    # the sim's lff_msgs/TrialOutcome
    outcome_topic: /lff/trial_outcome
    # teach node to record with; empty: do not record
    teach_node: teach
    # DemoInfo.demonstrator; empty: scripted-hand-<seed>
    demonstrator: ""
    # trial id the sim stamps on its verdict
    trial_id: 1
    # guiding after the verdict [s]
    tail: 0.2
    # the sim steps once per guide message (lockstep mode): anything else fails the demonstration
    lockstep: true
    # most guides per second of wall time (lockstep: control periods per second) [1/s]
    max_rate: 1000.0
    # wall time for each wait (services, the demonstration) [s]
    timeout: 60.0
