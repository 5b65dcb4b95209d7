rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 4203629888
  files:
  - duration:
      nanoseconds: 4203629888
    message_count: 260
    path: nao_basket_20261214-205641_1.mcap
    starting_time:
      nanoseconds_since_epoch: 1797281801827945758
  message_count: 260
  relative_file_paths:
  - nao_basket_20261214-205641_1.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1797281801827945758
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 127
    topic_metadata:
      name: /skeleton
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 10
        durability: volatile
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
      type: lff_msgs/msg/Skeleton
      type_description_hash: 
        RIHS01_830d6b04bf1db58270c514a5bddc3c362c2204a2cbed8d7f65c4f7e63b10bc2a
  - message_count: 120
    topic_metadata:
      name: /teach/mapped_joints
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 10
        durability: volatile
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
      type: sensor_msgs/msg/JointState
      type_description_hash: 
        RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 12
    topic_metadata:
      name: /joint_states
      offered_qos_profiles:
      - avoid_ros_namespace_conventions: false
        deadline:
          nsec: 854775807
          sec: 9223372036
        depth: 10
        durability: volatile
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
      type: sensor_msgs/msg/JointState
      type_description_hash: 
        RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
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
