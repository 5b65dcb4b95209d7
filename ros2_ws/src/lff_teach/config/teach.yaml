# Parameters of `ros2 run lff_teach teach` (node teach), at their
# defaults. Generated from the node's parameter table by tools/param_files.py.
#   ros2 run lff_teach teach --ros-args --params-file $(ros2 pkg prefix lff_teach)/share/lff_teach/config/teach.yaml
# An empty list means "the default" that the description gives.
/**:
  ros__parameters:
    # what is recorded (one of: kinesthetic, skeleton, device)
    mode: kinesthetic
    # kinesthetic: the joints demonstrated, in the learner's order (DemoInfo.joints); empty: every
    # joint of the first /joint_states message. Skeleton mode records RShoulderPitch
    joints: []
    # bags go to <output_dir>/<task>_<YYYYmmdd-HHMMSS>_<n>; ~/label relabels only bags under it
    output_dir: demos
    # DemoInfo.task when StartDemo.task is empty (then one of the two is needed)
    task: ""
    # DemoInfo.robot; empty: wam (kinesthetic), nao (skeleton), ur5 (device)
    robot: ""
    # DemoInfo.demonstrator when StartDemo gives none
    demonstrator: ""
    # kinesthetic input (sensor_msgs/JointState)
    state_topic: /joint_states
    # kinesthetic: a teleoperator's actions (sensor_msgs/JointState, e.g. /lff/grasp_action)
    # recorded beside the states under the same name; empty: none
    action_topic: ""
    # skeleton input (lff_msgs/Skeleton)
    skeleton_topic: /skeleton
    # device input: the teaching device tip's tracked pose (geometry_msgs/PoseStamped)
    pose_topic: /lff/tracked_pose
    # device mode: the rate poses are recorded at ([HDM20]: 5 Hz); a pose is kept when its stamp is
    # at least 1/sample_rate after the last kept one [Hz]
    sample_rate: 5.0
    # kinesthetic and device: longest wait of a ~/stop with until_stamp_ns for the state (pose) at
    # that stamp (wall time); then the take is kept as incomplete [s]
    stop_timeout: 10.0
    # skeleton mode: each usable frame mapped to NAO joints
    view_topic: ~/nao_joint_states
    # throw refinement: elbow roll where the kept extension starts [rad]
    start_angle: 1.8
    # throw refinement: elbow roll where it ends [rad]
    end_angle: 0.5
    # RShoulderPitch of the most bent elbow [rad]
    target_min: -2.08567
    # RShoulderPitch of the most extended elbow [rad]
    target_max: 2.08567
    # rate of the refined throw [Hz]
    resample_rate: 30.0
    # longest gap between valid frames in the extension [s]
    max_gap: 0.12
    # fewest valid frames in the extension
    min_samples: 5
    # lowest tracking confidence of an arm joint used
    min_confidence: 0.5
    # read commands from stdin (s, x, l success|failure [mode], q)
    interactive: false
