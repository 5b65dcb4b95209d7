# The teach node's parameters with their defaults:
#     ros2 run lff_teach teach --ros-args --params-file <share>/lff_teach/config/teach.yaml
# (or this file from the source tree). "/**" applies them whatever the node is renamed to.
/**:
  ros__parameters:
    mode: kinesthetic             # kinesthetic | skeleton
    # Kinesthetic: the joints demonstrated, in the order the learner uses (DemoInfo.joints);
    # empty: every joint of the first /joint_states message. Skeleton mode records
    # RShoulderPitch. (rcl reads an empty list as "not set", which means empty here.)
    joints: []
    output_dir: demos             # bags go to <output_dir>/<task>_<YYYYmmdd-HHMMSS>_<n>
    task: ""                      # when StartDemo.task is empty (then one of the two is needed)
    robot: ""                     # DemoInfo.robot; empty: wam (kinesthetic), nao (skeleton)
    demonstrator: ""              # when StartDemo.demonstrator is empty
    state_topic: /joint_states    # kinesthetic input (sensor_msgs/JointState)
    skeleton_topic: /skeleton     # skeleton input (lff_msgs/Skeleton)
    view_topic: ~/nao_joint_states  # skeleton mode: each usable frame as NAO joints
    # Throw refinement (002 Sect. IV), skeleton mode.
    start_angle: 1.8              # elbow roll [rad] where the kept extension starts
    end_angle: 0.5                # elbow roll [rad] where it ends
    target_min: -2.08567          # RShoulderPitch [rad] of the most bent elbow
    target_max: 2.08567           # RShoulderPitch [rad] of the most extended elbow
    resample_rate: 30.0           # [Hz] of the refined throw
    max_gap: 0.12                 # [s] longest gap between valid frames in the extension
    min_samples: 5                # fewest valid frames in the extension
    min_confidence: 0.5           # lowest tracking confidence of an arm joint used
    interactive: false            # true: commands on stdin (s, x, l success|failure [mode], q)
    use_sim_time: false
