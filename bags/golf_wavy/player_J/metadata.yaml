rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 2500000000
  files:
  - duration:
      nanoseconds: 2500000000
    message_count: 7
    path: player_J.mcap
    starting_time:
      nanoseconds_since_epoch: 1000000000
  message_count: 7
  relative_file_paths:
  - player_J.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1000000000
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 3
    topic_metadata:
      name: /lff/trial_parameters
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 1
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: lff_msgs/msg/TrialParameters
      type_description_hash: 
        RIHS01_9e31016beecdd736ae1c33524fb236e0b24be2c370f2f987c8e74edbba214fb2
  - message_count: 3
    topic_metadata:
      name: /lff/trial_outcome
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 1
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: lff_msgs/msg/TrialOutcome
      type_description_hash: 
        RIHS01_7a333ed2a95af921af6126afb09bdb14837944042ee1dabc445ad79c930371f8
  - message_count: 1
    topic_metadata:
      name: /lff/demo_info
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 1
        durability: transient_local
        history: keep_last
        lifespan:
          nsec: 854775807
          sec: 9223372036
        liveliness: automatic
        liveliness_lease_duration:
          nsec: 854775807
          sec: 9223372036
        reliability: reliable
      serialization_format: cdr
      type: lff_msgs/msg/DemoInfo
      type_description_hash: 
        RIHS01_5c46635a7d95223c51a33a6e42e05792cfb61aa6ea41b6c92ee970bd601168d7
  version: 9
