"""The rclpy helpers every node of the project uses: start-up and exit codes
(:mod:`~lff_common.ros.startup`), service calls that survive discovery races
(:mod:`~lff_common.ros.calls`), declared parameters (:mod:`~lff_common.ros.parameters`), QoS
profiles (:mod:`~lff_common.ros.qos`), work on a spinning executor's thread
(:mod:`~lff_common.ros.spinning`) and action goals (:mod:`~lff_common.ros.goals`).
"""
