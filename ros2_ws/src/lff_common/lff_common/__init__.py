"""What every lff package shares, at the bottom of the dependency order.

ROS-free: :mod:`lff_common.bags` (the one store of data), :mod:`lff_common.validation`,
:mod:`lff_common.params` (declared parameter tables), :mod:`lff_common.interfaces` (names and
QoS), :mod:`lff_common.outcome` (session status and exit codes), :mod:`lff_common.atomic` and
:mod:`lff_common.processes`. Only :mod:`lff_common.ros` imports rclpy.
"""
