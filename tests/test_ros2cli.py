"""The ``ros2`` stand-in (tools/ros2cli.py), run as the real ``ros2`` command in a subprocess.

Every graph command gets a generous ``--spin-time``: it returns as soon as discovery settles, so
the large value only bounds a slow discovery. Names carry this process's id because other
processes may share the DDS domain.
"""
from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import time
from pathlib import Path
from types import SimpleNamespace

import pytest
import rclpy
from builtin_interfaces.msg import Duration
from geometry_msgs.msg import Point
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import StoragePlugin, Writer
from std_msgs.msg import String

from lff_common import interfaces
from lff_common.ros.qos import profile
from lff_msgs.msg import ModelStatus, Skeleton, TrialOutcome
from lff_common.bags.typestore import typestore

ROOT = Path(__file__).resolve().parent.parent
MSG_SRC = ROOT / "ros2_ws" / "src" / "lff_msgs"
SPIN = ("--spin-time", "20")
TIMEOUT_S = 60
PREFIX = f"/cli_{os.getpid()}"
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
HZ_LINE = re.compile(r"average rate: (\d+\.\d{3})\n\tmin: (\d+\.\d{3})s max: (\d+\.\d{3})s "
                     r"std dev: (\d+\.\d{5})s window: (\d+)")


# Fast DDS writes its own log lines to stdout (e.g. errors about a shared-memory port lock that a
# killed process left in /dev/shm); they are not the command's output.
DDS_LOG_LINE = re.compile(r"^(\x1b\[[0-9;]*m)*\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3} .*\n?",
                          re.MULTILINE)


def without_dds_log(text: str) -> str:
    return DDS_LOG_LINE.sub("", text)


def ros2(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    """Run ``ros2 args`` to its end; stdout and stderr without Fast DDS's log lines."""
    result = subprocess.run(["ros2", *args], capture_output=True, text=True, timeout=TIMEOUT_S,
                            env=None if env is None else {**os.environ, **env})
    result.stdout, result.stderr = without_dds_log(result.stdout), without_dds_log(result.stderr)
    return result


@pytest.fixture(scope="module")
def cli():
    """tools/ros2cli.py as a module, for its pure functions."""
    spec = importlib.util.spec_from_file_location("ros2cli", ROOT / "tools" / "ros2cli.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# --- ros2 run -------------------------------------------------------------------------------

def test_run_passes_ros_args_to_the_node(ros, launch):
    launch.group.start("learner2", ["ros2", "run", "lff_learner", "learner", "--ros-args",
                                    "-p", "method:=mean", "-r", "__node:=learner2"])
    ros.wait_for_node("learner2")
    status = ros.subscribe(ModelStatus, "/learner2/status", profile(interfaces.STATUS_QOS), wait_for_publishers=1)
    assert status.wait_for(1)[0].method == "mean"


@pytest.mark.parametrize("args, message", [
    (("no_such_package", "learner"), "Package not found"),
    (("lff_learner", "no_such_executable"), "No executable found"),
])
def test_run_reports_unknown_package_or_executable(args, message):
    result = ros2("run", *args)
    assert (result.returncode, result.stderr.strip(), result.stdout) == (1, message, "")


# --- ros2 node list / topic list ------------------------------------------------------------

def test_node_list_shows_nodes_by_full_name_sorted_and_hides_hidden_ones(ros):
    visible = rclpy.create_node(f"probe_{os.getpid()}", namespace=PREFIX)
    hidden = rclpy.create_node(f"_hidden_probe_{os.getpid()}", namespace=PREFIX)
    try:
        lines = ros2("node", "list", *SPIN).stdout.splitlines()
        everything = ros2("node", "list", "-a", *SPIN).stdout.splitlines()
    finally:
        visible.destroy_node()
        hidden.destroy_node()
    assert f"{PREFIX}/probe_{os.getpid()}" in lines
    assert "/lff_test_harness" in lines
    assert lines == sorted(lines)
    assert f"{PREFIX}/_hidden_probe_{os.getpid()}" not in lines
    assert f"{PREFIX}/_hidden_probe_{os.getpid()}" in everything


def test_topic_list_shows_topics_sorted_with_their_types(ros):
    topic = f"{PREFIX}/outcome_list"
    publisher = ros.publisher(TrialOutcome, topic)
    try:
        typed = ros2("topic", "list", "-t", *SPIN).stdout.splitlines()
        plain = ros2("topic", "list", *SPIN).stdout.splitlines()
    finally:
        ros.node.destroy_publisher(publisher)
    assert f"{topic} [lff_msgs/msg/TrialOutcome]" in typed
    assert "/rosout [rcl_interfaces/msg/Log]" in typed
    assert topic in plain
    assert plain == sorted(plain)


# --- ros2 topic echo ------------------------------------------------------------------------

def trial_outcome() -> TrialOutcome:
    msg = TrialOutcome(trial_id=7, task="flipup", robot="wam", success=False,
                       label_source="auto", reward=0.25, grade=TrialOutcome.GRADE_BETTER,
                       duration=Duration(sec=2, nanosec=500_000_000), bag_path="",
                       note="fell back: 41 deg", failure_mode="too_little")
    msg.header.stamp.sec = 12
    msg.header.frame_id = "world"
    return msg


TRIAL_OUTCOME_YAML = """\
header:
  stamp:
    sec: 12
    nanosec: 0
  frame_id: world
trial_id: 7
task: flipup
robot: wam
success: false
label_source: auto
reward: 0.25
grade: 1
duration:
  sec: 2
  nanosec: 500000000
bag_path: ''
note: 'fell back: 41 deg'
failure_mode: too_little
---
"""

SKELETON_YAML = """\
header:
  stamp:
    sec: 0
    nanosec: 0
  frame_id: kinect
joint_names:
- neck
- right_hand
positions:
- x: 0.5
  y: -0.25
  z: 1.5
- x: 0.0
  y: 0.0
  z: 2.0
confidence:
- 1.0
- 0.5
---
"""


def skeleton() -> Skeleton:
    msg = Skeleton(joint_names=["neck", "right_hand"],
                   positions=[Point(x=0.5, y=-0.25, z=1.5), Point(z=2.0)], confidence=[1.0, 0.5])
    msg.header.frame_id = "kinect"
    return msg


@pytest.mark.parametrize("name, message, options, expected", [
    ("outcome", trial_outcome(), (), TRIAL_OUTCOME_YAML),
    ("skeleton", skeleton(), (), SKELETON_YAML),
    ("outcome_field", trial_outcome(), ("--field", "duration"),
     "sec: 2\nnanosec: 500000000\n---\n"),
    ("outcome_primitive", trial_outcome(), ("--field", "header.frame_id"), "world\n---\n"),
])
def test_echo_once_prints_a_latched_message_as_yaml(ros, name, message, options, expected):
    """Published once before echo starts: only a transient-local subscription (chosen because
    the publisher is) receives it."""
    topic = f"{PREFIX}/echo_{name}"
    publisher = ros.publisher(type(message), topic, LATCHED)
    publisher.publish(message)
    try:
        result = ros2("topic", "echo", "--once", topic, *options, *SPIN)
    finally:
        ros.node.destroy_publisher(publisher)
    assert (result.returncode, result.stdout) == (0, expected), result.stderr


def test_echo_waits_for_a_publisher_and_matches_best_effort(ros, launch):
    """A reliable subscription would never match a best-effort publisher."""
    topic = f"{PREFIX}/echo_late"
    echo = launch.group.start("echo", ["ros2", "topic", "echo", topic, "--once",
                                       "--field", "data", "--spin-time", "0.5"])
    assert echo.wait_for_output(
        f"WARNING: topic [{topic}] does not appear to be published yet", TIMEOUT_S), echo.log_text()
    publisher = ros.publisher(String, topic, BEST_EFFORT)
    try:
        # best effort, volatile: keep publishing until the late subscriber has one and exits
        deadline = time.monotonic() + TIMEOUT_S
        while echo.running() and time.monotonic() < deadline:
            publisher.publish(String(data="hello: world"))
            time.sleep(0.05)
    finally:
        ros.node.destroy_publisher(publisher)
    assert echo.poll() == 0, echo.log_text()
    assert without_dds_log(echo.log_text()).endswith("hello: world\n---\n")


def test_echo_qos_override_reaches_a_latched_publisher_among_volatile_ones(ros):
    """By default a volatile subscription (not every publisher is transient local) would miss
    the latched message; a reliable transient-local one matches the latched publisher only
    (history reaches reliable readers only)."""
    topic = f"{PREFIX}/echo_override"
    latched = ros.publisher(String, topic, LATCHED)
    volatile = ros.publisher(String, topic, QoSProfile(depth=10))
    latched.publish(String(data="latched"))
    try:
        result = ros2("topic", "echo", "--once", "--field", "data",
                      "--qos-durability", "transient_local", "--qos-reliability", "reliable",
                      topic, *SPIN)
    finally:
        ros.node.destroy_publisher(latched)
        ros.node.destroy_publisher(volatile)
    assert (result.returncode, result.stdout) == (0, "latched\n---\n"), result.stderr


def offered(reliability: ReliabilityPolicy, durability: DurabilityPolicy) -> SimpleNamespace:
    """A publisher's endpoint info as far as echo's QoS choice reads it."""
    return SimpleNamespace(qos_profile=QoSProfile(depth=1, reliability=reliability,
                                                  durability=durability))


RELIABLE_LATCHED = offered(ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL)
RELIABLE_VOLATILE = offered(ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE)
BEST_EFFORT_LATCHED = offered(ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.TRANSIENT_LOCAL)


@pytest.mark.parametrize("options, publishers, reliability, durability", [
    ((), [RELIABLE_LATCHED], "RELIABLE", "TRANSIENT_LOCAL"),
    ((), [RELIABLE_LATCHED, RELIABLE_VOLATILE], "RELIABLE", "VOLATILE"),
    ((), [RELIABLE_LATCHED, BEST_EFFORT_LATCHED], "BEST_EFFORT", "TRANSIENT_LOCAL"),
    (("--qos-reliability", "reliable"), [BEST_EFFORT_LATCHED], "RELIABLE", "VOLATILE"),
    (("--qos-durability", "transient_local"), [RELIABLE_VOLATILE], "BEST_EFFORT",
     "TRANSIENT_LOCAL"),
])
def test_echo_qos_matches_publishers_unless_told(cli, options, publishers, reliability,
                                                 durability):
    """ros2cli's rule: the sensor-data profile (best effort, volatile) with the given policies,
    else the strongest policies that every publisher offers."""
    args = cli.build_parser().parse_args(["topic", "echo", "/x", *options])
    qos = cli.echo_qos(args, publishers)
    assert (qos.reliability.name, qos.durability.name) == (reliability, durability)


# --- ros2 topic hz --------------------------------------------------------------------------

def test_hz_report_line_matches_hand_computed_statistics(cli):
    # deltas 19 ms and 21 ms: mean 20 ms (50 Hz), population std dev 1 ms
    assert cli.hz_report([19_000_000, 21_000_000]) == (
        "average rate: 50.000\n\tmin: 0.019s max: 0.021s std dev: 0.00100s window: 2")
    with pytest.raises(ValueError, match="deltas_ns"):
        cli.hz_report([])


def test_hz_measures_a_50_hz_publisher(ros, launch):
    topic = f"{PREFIX}/hz"
    publisher = ros.publisher(String, topic)
    timer = ros.node.create_timer(0.02, lambda: publisher.publish(String(data="tick")))
    hz = launch.group.start("hz", ["ros2", "topic", "hz", topic, "--window", "40", *SPIN])
    try:
        ros.wait_until(lambda: any(int(m[4]) == 40 for m in HZ_LINE.findall(hz.log_text()))
                       or not hz.running(), TIMEOUT_S, "a report over a full window")
    finally:
        ros.node.destroy_timer(timer)
        ros.node.destroy_publisher(publisher)
    reports = HZ_LINE.findall(hz.log_text())
    assert reports, hz.log_text()
    assert all(int(window) <= 40 for *_, window in reports)
    rate, low, high, std_dev, _ = map(float, next(r for r in reports if r[4] == "40"))
    assert 40.0 <= rate <= 60.0
    rounding = 0.0005  # min and max are printed in whole milliseconds
    assert low - rounding <= 1.0 / rate <= high + rounding
    assert std_dev <= high - low + 2 * rounding


# --- ros2 interface show --------------------------------------------------------------------

def show(*args: str) -> list[str]:
    result = ros2("interface", "show", *args)
    assert result.returncode == 0, result.stderr
    return result.stdout.splitlines()


def test_interface_show_prints_the_file_and_expands_nested_types():
    lines = show("lff_msgs/msg/TrialOutcome")
    source = (MSG_SRC / "msg" / "TrialOutcome.msg").read_text().splitlines()
    assert [line for line in lines if not line.startswith("\t")] == [s.rstrip() for s in source]
    header = next(i for i, line in enumerate(lines) if line.startswith("std_msgs/Header header"))
    assert lines[header + 1:header + 5] == [
        "\tbuiltin_interfaces/Time stamp", "\t\tint32 sec", "\t\tuint32 nanosec",
        "\tstring frame_id"]
    duration = next(i for i, line in enumerate(lines)
                    if line.startswith("builtin_interfaces/Duration duration"))
    assert lines[duration + 1:duration + 3] == ["\tint32 sec", "\tuint32 nanosec"]


def test_interface_show_no_comments_keeps_only_declarations():
    lines = show("lff_msgs/msg/Skeleton", "--no-comments")
    assert lines == [
        "std_msgs/Header header",
        "\tbuiltin_interfaces/Time stamp", "\t\tint32 sec", "\t\tuint32 nanosec",
        "\tstring frame_id",
        "string[] joint_names",
        "geometry_msgs/Point[] positions", "\tfloat64 x", "\tfloat64 y", "\tfloat64 z",
        "float32[] confidence",
    ]


def test_interface_show_service_has_request_and_response():
    assert show("lff_msgs/srv/QueryVelocity", "--no-comments") == [
        "float64[] position", "float64[] previous", "---", "bool ok", "string message",
        "float64[] velocity", "float64[] mean_velocity", "float64 exploration",
        "uint32 iterations"]
    source = (MSG_SRC / "srv" / "QueryVelocity.srv").read_text().splitlines()
    assert show("lff_msgs/srv/QueryVelocity") == [s.rstrip() for s in source]


def test_interface_show_action_has_goal_result_and_feedback():
    lines = show("lff_msgs/action/RunSession", "--no-comments")
    assert lines.count("---") == 2
    feedback = lines[len(lines) - 1 - lines[::-1].index("---") + 1:]
    assert lines[0] == "string task"
    assert feedback[0] == "uint32 trial_id" and feedback[-2:] == ["string stop_reason",
                                                                 "float64[] parameters"]


@pytest.mark.parametrize("name", ["no_such_pkg/msg/Thing", "lff_msgs/msg/NoSuchThing",
                                  "lff_msgs/TrialOutcome", "lff_msgs/idl/TrialOutcome"])
def test_interface_show_rejects_unknown_types_in_one_line(name):
    result = ros2("interface", "show", name)
    assert result.returncode == 1
    assert result.stdout == ""
    assert len(result.stderr.strip().splitlines()) == 1 and name.split("/")[0] in result.stderr


# --- ros2 bag info / play -------------------------------------------------------------------

T0_NS = 1_700_000_000_250_000_000  # Nov 14 2023 22:13:20.25 UTC
BAG_TOPICS = {"/lff/trial_outcome": ("lff_msgs/msg/TrialOutcome", trial_outcome(), (0, 1.0, 2.5)),
              "/notes": ("std_msgs/msg/String", String(data="note"), (0.5, 1.5))}
SERVICE_EVENT_AT_S = 2.0


def write_bag(path: Path) -> Path:
    """BAG_TOPICS' messages at T0_NS + their offsets (s) and one service event; the .mcap file."""
    store = typestore()
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        for topic, (msgtype, message, offsets) in BAG_TOPICS.items():
            connection = writer.add_connection(topic, msgtype, typestore=store)
            for offset in offsets:
                writer.write(connection, T0_NS + round(offset * 1e9), serialize_message(message))
        # rosbags knows no service types: the event's definition is given, its data is not read
        events = writer.add_connection("/learner/query_velocity/_service_event",
                                       "lff_msgs/srv/QueryVelocity_Event", msgdef="bool ok",
                                       rihs01="RIHS01_" + "0" * 64)
        writer.write(events, T0_NS + round(SERVICE_EVENT_AT_S * 1e9), b"\x00\x01\x00\x00\x01")
    (storage,) = path.glob("*.mcap")
    return storage


def test_bag_info_summarises_a_bag_like_rosbag2(tmp_path):
    bag = tmp_path / "trial_0001"
    storage = write_bag(bag)
    size = storage.stat().st_size
    assert 1024 <= size < 1024 ** 2  # so KiB is rosbag2's unit for it
    result = ros2("bag", "info", str(bag), env={"TZ": "UTC"})
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == [
        "",
        f"Files:             {storage.name}",
        f"Bag size:          {size / 1024:.1f} KiB",
        "Storage id:        mcap",
        "ROS Distro:        rosbags",
        "Duration:          2.500000000s",
        "Start:             Nov 14 2023 22:13:20.250000000 (1700000000.250000000)",
        "End:               Nov 14 2023 22:13:22.750000000 (1700000002.750000000)",
        "Messages:          5",
        "Topic information: Topic: /lff/trial_outcome | Type: lff_msgs/msg/TrialOutcome"
        " | Count: 3 | Serialization Format: cdr",
        "                   Topic: /notes | Type: std_msgs/msg/String | Count: 2"
        " | Serialization Format: cdr",
        "Service:           1",
        "Service information: Service: /learner/query_velocity"
        " | Type: lff_msgs/srv/QueryVelocity | Event Count: 1 | Serialization Format: cdr",
    ]


def corrupt_storage(bag: Path) -> None:
    write_bag(bag).write_bytes(b"not an mcap file")


def corrupt_metadata(bag: Path) -> None:
    write_bag(bag)
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: [unclosed\n")


@pytest.mark.parametrize("damage", [None, corrupt_storage, corrupt_metadata])
def test_bag_info_rejects_missing_or_corrupt_bags_in_one_line(tmp_path, damage):
    bag = tmp_path / "bag"
    if damage:
        damage(bag)
    result = ros2("bag", "info", str(bag))
    assert result.returncode == 1
    assert result.stdout == ""
    assert len(result.stderr.strip().splitlines()) == 1 and str(bag) in result.stderr


def bag_player_parameters(cli, argv: list[str]) -> dict:
    """The parameters a node gets from the ``ros2 run`` arguments of ``ros2 bag play argv``,
    as rcl itself parses them."""
    run_args = cli.bag_play_run_args(cli.build_parser().parse_args(["bag", "play", *argv]))
    assert run_args[:3] == ["lff_teach", "bag_player", "--ros-args"]
    context = rclpy.Context()
    rclpy.init(args=["bag_player", *run_args[2:]], context=context)
    try:
        node = rclpy.create_node("bag_player", context=context, start_parameter_services=False,
                                 automatically_declare_parameters_from_overrides=True)
        values = {name: node.get_parameter(name).value for name in
                  ("bag", "rate", "loop", "topics", "publish_clock") if node.has_parameter(name)}
        node.destroy_node()
    finally:
        rclpy.shutdown(context=context)
    return values


def test_bag_play_maps_options_onto_bag_player_parameters(cli):
    assert bag_player_parameters(
        cli, ["bags/flipup/demo 1", "-r", "2", "-l", "--topics", "/a", "/b", "--clock"]) == {
        "bag": "bags/flipup/demo 1", "rate": 2.0, "loop": True, "topics": ["/a", "/b"],
        "publish_clock": True}
    # no --topics: the parameter is left out, so every topic plays
    assert bag_player_parameters(cli, ["true"]) == {
        "bag": "true", "rate": 1.0, "loop": False, "publish_clock": False}


@pytest.mark.parametrize("rate", ["0", "-1", "fast"])
def test_bag_play_rejects_a_non_positive_rate(rate):
    result = ros2("bag", "play", "some_bag", "-r", rate)
    assert result.returncode == 2 and "--rate" in result.stderr


def test_pkg_prefix_names_the_install_of_a_package():
    found = ros2("pkg", "prefix", "lff_learner")
    assert found.returncode == 0
    assert (Path(found.stdout.strip()) / "share" / "lff_learner" / "config" /
            "learner.yaml").is_file()
    missing = ros2("pkg", "prefix", "no_such_package")
    assert missing.returncode == 1 and "Package not found" in missing.stderr
