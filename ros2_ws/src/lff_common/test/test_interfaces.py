"""The interface names and QoS descriptions, and their rclpy and rosbags forms."""
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy, qos_profile_sensor_data
from rosbags.interfaces import QosDurability, QosReliability

from lff_common import interfaces
from lff_common.bags import QOS_LATCHED, QOS_SENSOR_DATA
from lff_common.ros.qos import profile


def test_private_endpoints_are_absolute():
    assert interfaces.endpoint("/learner/", "fit") == "/learner/fit"
    assert interfaces.endpoint(interfaces.SIM_NODE, "reset") == "/sim_bridge/reset"


def test_rclpy_profiles_follow_the_descriptions():
    latched = profile(interfaces.LATCHED)
    assert latched.reliability == ReliabilityPolicy.RELIABLE and latched.depth == 1
    assert latched.durability == DurabilityPolicy.TRANSIENT_LOCAL
    sensor = profile(interfaces.SENSOR_DATA)
    assert (sensor.reliability, sensor.depth, sensor.durability) == (
        qos_profile_sensor_data.reliability, qos_profile_sensor_data.depth,
        qos_profile_sensor_data.durability)
    assert profile(interfaces.LATCHED) is latched  # made once


def test_bags_record_the_same_profiles():
    assert QOS_LATCHED.reliability == QosReliability.RELIABLE and QOS_LATCHED.depth == 1
    assert QOS_LATCHED.durability == QosDurability.TRANSIENT_LOCAL
    assert QOS_SENSOR_DATA.reliability == QosReliability.BEST_EFFORT
