"""The interface names and QoS descriptions, and their rclpy and rosbags forms."""
from types import SimpleNamespace

from rclpy.qos import DurabilityPolicy, ReliabilityPolicy, qos_profile_sensor_data
from rosbags.interfaces import QosDurability, QosReliability

from lff_common import interfaces
from lff_common.bags import QOS_LATCHED, QOS_SENSOR_DATA
from lff_common.ros.qos import profile, recording_qos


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


def publishers(*policies):
    """Stand-ins for ``Node.get_publishers_info_by_topic``'s entries."""
    return [SimpleNamespace(qos_profile=SimpleNamespace(reliability=p)) for p in policies]


def test_a_recorder_is_reliable_only_when_every_publisher_is():
    reliable, best_effort = ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT
    spec = interfaces.TEACH_STREAM
    qos, why = recording_qos(spec, publishers(reliable))
    assert qos == interfaces.Qos(reliable=True, depth=spec.depth) and why == \
        "1 publisher, all reliable"
    assert recording_qos(spec, publishers(reliable, reliable)) == (
        interfaces.Qos(True, spec.depth), "2 publishers, all reliable")
    for mixed in (publishers(reliable, best_effort), publishers(best_effort),
                  publishers(reliable, ReliabilityPolicy.UNKNOWN)):
        qos, why = recording_qos(spec, mixed)
        assert qos == interfaces.Qos(reliable=False, depth=spec.depth)
        assert why.endswith(", 1 best effort")
    assert recording_qos(interfaces.EVENTS, []) == (
        interfaces.Qos(reliable=False, depth=interfaces.EVENTS.depth), "no publisher yet")
    latched = recording_qos(interfaces.LATCHED, publishers(reliable))[0]
    assert latched == interfaces.LATCHED  # depth and durability are the recorder's own
