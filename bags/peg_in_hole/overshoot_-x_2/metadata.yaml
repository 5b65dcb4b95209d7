rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration: {nanoseconds: 10000000000}
  files:
  - duration: {nanoseconds: 10000000000}
    message_count: 52
    path: peg_in_hole_19700101-000002_1.1.mcap
    starting_time: {nanoseconds_since_epoch: 0}
  message_count: 52
  relative_file_paths: [peg_in_hole_19700101-000002_1.1.mcap]
  ros_distro: rosbags
  starting_time: {nanoseconds_since_epoch: 0}
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 51
    topic_metadata:
      name: /lff/tracked_pose
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline: {nsec: 854775807, sec: 9223372036}
        depth: 10
        durability: volatile
        history: keep_last
        lifespan: {nsec: 854775807, sec: 9223372036}
        liveliness: automatic
        liveliness_lease_duration: {nsec: 854775807, sec: 9223372036}
        reliability: reliable
      serialization_format: cdr
      type: geometry_msgs/msg/PoseStamped
      type_description_hash: 
        RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8
  - message_count: 1
    topic_metadata:
      name: /lff/demo_info
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline: {nsec: 854775807, sec: 9223372036}
        depth: 1
        durability: transient_local
        history: keep_last
        lifespan: {nsec: 854775807, sec: 9223372036}
        liveliness: automatic
        liveliness_lease_duration: {nsec: 854775807, sec: 9223372036}
        reliability: reliable
      serialization_format: cdr
      type: lff_msgs/msg/DemoInfo
      type_description_hash: 
        RIHS01_5c46635a7d95223c51a33a6e42e05792cfb61aa6ea41b6c92ee970bd601168d7
  version: 9
