# The kinesthetic demonstrator's parameters with their defaults:
#     ros2 run lff_teach demonstrator --ros-args --params-file <share>/lff_teach/config/demonstrator.yaml
# (or this file from the source tree). "/**" applies them whatever the node is renamed to.
/**:
  ros__parameters:
    task: flipup                  # a scripted 1-D task: flipup | basket | nao_basket
    kind: too_little              # the attempt aimed at: a failure mode of the task, or success
    seed: 0                       # seed of this demonstration's variability (>= 0)
    # Variability, drawn uniformly from the seed (lff_teach.hand.Variability).
    peak_spread: 0.03             # peak velocity x [1 - s, 1 + s] of the reference attempt's
    amplitude_spread: 0.02        # extent of the motion x [1 - s, 1 + s]
    onset: 0.2                    # [s] rest before the motion ...
    timing_jitter: 0.1            # [s] ... plus up to this much
    tremor_amplitude: 0.0005      # [rad] RMS tremor the torque noise would give the free joint
    tremor_low: 8.0               # [Hz] tremor band (physiological tremor: 8-12 Hz)
    tremor_high: 12.0
    # The hand: a position loop on the joint's inertia (plus its feed-forward).
    hand_frequency: 4.0           # [Hz] natural frequency
    hand_damping_ratio: 0.9
    # Peers.
    sim_node: sim_bridge          # its ~/reset, ~/pause and ~/guide
    state_topic: /joint_states
    guide_topic: ""               # empty: /<sim_node>/guide
    outcome_topic: /lff/trial_outcome
    teach_node: teach             # records the demonstration; empty: do not record
    demonstrator: ""              # DemoInfo.demonstrator; empty: scripted-hand-<seed>
    trial_id: 1                   # the sim stamps it on its verdict
    tail: 0.2                     # [s] guiding after the verdict, then the take stops
    lockstep: true                # the sim steps once per guide: anything else fails the run
    max_rate: 1000.0              # most guides per wall second (lockstep: 2 x real time)
    settle: 0.2                   # [s] for the teach node to write the last states before the stop
    timeout: 60.0                 # [s] for each wait (services, the demonstration)
