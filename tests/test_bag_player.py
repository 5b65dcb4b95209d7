"""The bag player over DDS: timing against the bag's, rate, /clock, topic filter, loop, rate 0,
bad bags, and ``ros2 bag play`` through the stand-in.

The messages are taken by a node of this file spun by its own single-threaded executor, and
timed by their source timestamp (when the player wrote each one), so neither the test's executor
nor the middleware's receiving thread on a loaded machine can blur the player's timing.
"""
import itertools
import os
import threading

import numpy as np
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from lff_msgs.msg import DemoInfo
from lff_common.bags import (DEMO_INFO_TOPIC, FLOAT64_MULTI_ARRAY_TYPE, JOINT_STATES_TOPIC,
                            QOS_LATCHED, QOS_RELIABLE, QOS_SENSOR_DATA, BagRecorder,
                            DemoInfoData, JointStates, float64_multi_array_message,
                            write_demo_bag)
from lff_common.ros.startup import spin_in_thread
from lff_teach.playback import load_playlist, publisher_qos

RATE_HZ = 200.0
SAMPLES = 400  # 2 s
T0 = 1_700_000_000.0  # bag time of the first sample [s]
TOLERANCE = 0.05
#: The player's start_delay where a test needs every message: more than the 350 ms measured
#: between the player matching a subscriber and the subscriber matching the player.
START_DELAY = 1.5
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
_names = itertools.count()


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    """2 s of 200 Hz JointState (two joints) and a DemoInfo, header stamps = log times."""
    t = T0 + np.arange(SAMPLES) / RATE_HZ
    positions = np.column_stack([np.arange(SAMPLES), -np.arange(SAMPLES)]) * 1e-3
    info = DemoInfoData(task="flipup", robot="wam", joints=("a",), labelled=True,
                        failure_mode="too_much", demonstrator="player-test")
    return write_demo_bag(tmp_path_factory.mktemp("player") / "demo",
                               JointStates(names=["a", "b"], stamps=t, positions=positions), info)


class Listener:
    """Messages on one topic with the times the publisher wrote them [ns]."""

    def __init__(self, node, msg_type, topic, qos):
        # (the sample's source timestamp [ns], message): when the player wrote it, so the
        # timing checks measure the player, not this process's scheduling on a loaded machine
        self.received = []
        self._cond = threading.Condition()
        self.sub = node.create_subscription(msg_type, topic, self._take, qos)

    def _take(self, msg, info):
        with self._cond:
            self.received.append((info["source_timestamp"], msg))
            self._cond.notify_all()

    def wait_for(self, count, timeout=20.0):
        with self._cond:
            assert self._cond.wait_for(lambda: len(self.received) >= count, timeout), \
                f"got {len(self.received)} of {count} messages in {timeout} s"

    @property
    def messages(self):
        with self._cond:
            return [msg for _, msg in self.received]


@pytest.fixture
def listen(ros):
    node = Node(f"player_listener_{os.getpid()}_{next(_names)}")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    thread = spin_in_thread(executor)

    def subscribe(msg_type, topic, qos=RELIABLE):
        return Listener(node, msg_type, topic, qos)
    yield subscribe
    executor.shutdown()
    thread.join()
    node.destroy_node()


def play(launch, bag_path, **params):
    name = f"bag_player_{os.getpid()}_{next(_names)}"
    return launch.run("lff_teach", "bag_player", name=name,
                      params={"bag": str(bag_path), "start_delay": START_DELAY, **params},
                      remaps={"__node": name})


def exit_status(ros, proc, timeout=30.0):
    ros.wait_until(lambda: not proc.running(), timeout, f"{proc.name} to exit")
    return proc.poll()


def stamp_seconds(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def check_timing(received, rate, first=0):
    """``received`` (write time [ns], message) are the samples from ``first`` on, every one,
    in order, written on the bag's schedule scaled by ``rate``."""
    arrivals = np.array([t for t, _ in received], dtype=np.int64)
    stamps = np.array([stamp_seconds(m) for _, m in received])
    np.testing.assert_allclose(stamps, T0 + np.arange(first, SAMPLES) / RATE_HZ, atol=1e-6)
    span = (arrivals[-1] - arrivals[0]) * 1e-9
    scaled = (stamps[-1] - stamps[0]) / rate
    assert span == pytest.approx(scaled, rel=TOLERANCE)
    gaps = np.diff(arrivals) * 1e-9
    assert np.median(gaps) == pytest.approx(1 / RATE_HZ / rate, rel=TOLERANCE)
    # each message on its own deadline: no bunching, no drift. A player descheduled for a while
    # on a loaded machine (once 20 of 400 messages over 50 ms late in a CI run) sends the late
    # ones at once and is on schedule again: 10 % of the messages may be late.
    lateness = (arrivals - arrivals[0]) * 1e-9 - (stamps - stamps[0]) / rate
    assert np.median(np.abs(lateness)) < 0.01 * scaled
    assert np.percentile(np.abs(lateness), 90) < TOLERANCE * scaled


@pytest.mark.parametrize("rate", [1.0, 2.0])
def test_plays_on_the_bags_timing(ros, launch, listen, bag, rate):
    states = listen(JointState, JOINT_STATES_TOPIC)
    labels = listen(DemoInfo, DEMO_INFO_TOPIC, LATCHED)
    clock = listen(Clock, "/clock")
    proc = play(launch, bag, rate=rate, publish_clock=rate == 2.0)
    assert exit_status(ros, proc) == 0, proc.log_text()
    assert len(states.received) == SAMPLES
    check_timing(states.received, rate)
    (label,) = labels.messages
    assert (label.task, label.failure_mode, label.demonstrator) == \
        ("flipup", "too_much", "player-test")
    ticks = [m.clock.sec + m.clock.nanosec * 1e-9 for m in clock.messages]
    if rate == 2.0:  # /clock is the bag time of each message as it goes out
        assert ticks[0] == pytest.approx(T0) and ticks[-1] == pytest.approx(T0 + 399 / RATE_HZ)
        assert np.all(np.diff(ticks) >= 0)
        assert set(np.round(ticks, 6)) <= set(np.round(T0 + np.arange(SAMPLES) / RATE_HZ, 6))
    else:
        assert ticks == []
    assert "done: 401 messages" in proc.log_text()


def test_topic_filter_plays_only_those(ros, launch, listen, bag):
    states = listen(JointState, JOINT_STATES_TOPIC)
    labels = listen(DemoInfo, DEMO_INFO_TOPIC, LATCHED)
    proc = play(launch, bag, topics=[DEMO_INFO_TOPIC], wait_for_subscribers=10.0)
    assert exit_status(ros, proc) == 0, proc.log_text()
    labels.wait_for(1)
    assert states.received == []  # the player has exited: nothing more can come


def test_loop_plays_again_until_stopped(ros, launch, listen, bag):
    states = listen(JointState, JOINT_STATES_TOPIC)
    proc = play(launch, bag, rate=10.0, loop=True)
    states.wait_for(2 * SAMPLES + 1)  # two passes and the start of a third
    assert proc.running()
    stamps = [stamp_seconds(m) for m in states.messages]
    passes = [stamps[k * SAMPLES:(k + 1) * SAMPLES] for k in range(2)]
    assert passes[0] == passes[1] == pytest.approx(T0 + np.arange(SAMPLES) / RATE_HZ)
    assert proc.stop() == 0
    assert "stopped:" in proc.log_text()


def test_rate_zero_sends_everything_at_once_reliably(ros, launch, listen, bag):
    states = listen(JointState, JOINT_STATES_TOPIC)
    proc = play(launch, bag, rate=0.0)
    assert exit_status(ros, proc) == 0, proc.log_text()
    stamps = [stamp_seconds(m) for m in states.messages]
    assert stamps == pytest.approx(T0 + np.arange(SAMPLES) / RATE_HZ)  # every one, in order
    arrivals = [t for t, _ in states.received]
    assert (arrivals[-1] - arrivals[0]) * 1e-9 < SAMPLES / RATE_HZ / 2


def test_bad_bags_and_parameters_exit_2(ros, launch, bag, tmp_path):
    corrupt = tmp_path / "corrupt"
    corrupt.mkdir()
    for part in bag.iterdir():
        data = part.read_bytes()
        (corrupt / part.name).write_bytes(data[:len(data) // 2] if part.suffix == ".mcap"
                                          else data)
    wrong_type = tmp_path / "wrong_type"
    with BagRecorder(wrong_type) as recorder:
        recorder.add_topic(JOINT_STATES_TOPIC, FLOAT64_MULTI_ARRAY_TYPE)
        recorder.write_message(JOINT_STATES_TOPIC, 1, float64_multi_array_message([1.0]))
    cases = {  # started together, waited for together
        "missing": ({"bag": str(tmp_path / "nope")}, [str(tmp_path / "nope"), "does not exist"]),
        "corrupt": ({"bag": str(corrupt)}, [str(corrupt), "truncated or corrupt MCAP file",
                                            "demo.mcap"]),
        "wrong_type": ({"bag": str(wrong_type)},
                       [f"{JOINT_STATES_TOPIC} has type {FLOAT64_MULTI_ARRAY_TYPE}"]),
        "no_topic": ({"bag": str(bag), "topics": ["/nope"]},
                     ["topics not in the bag: /nope", JOINT_STATES_TOPIC]),
        "no_bag": ({}, ["bag is required"]),
        "bad_rate": ({"bag": str(bag), "rate": -1.0}, ["rate must be >= 0"]),
    }
    procs = {case: launch.run("lff_teach", "bag_player", name=case, params=params)
             for case, (params, _) in cases.items()}
    for case, (_, expected) in cases.items():
        proc = procs[case]
        assert exit_status(ros, proc) == 2, f"{case}: {proc.log_text()}"
        for text in expected:
            assert text in proc.log_text(), f"{case}: {text!r} not in {proc.log_text()!r}"


def test_ros2_bag_play_end_to_end(ros, launch, listen, bag):
    states = listen(JointState, JOINT_STATES_TOPIC)
    labels = listen(DemoInfo, DEMO_INFO_TOPIC, LATCHED)
    clock = listen(Clock, "/clock")
    proc = launch.group.start("ros2_bag_play", ["ros2", "bag", "play", str(bag), "--clock"])
    assert exit_status(ros, proc) == 0, proc.log_text()
    # The default start_delay usually gets every message to a subscriber that is already
    # running; it cannot promise to (see start_delay). What must hold: what arrived is the
    # bag's tail, every message of it, on time, apart from the first few, which a subscriber
    # that matched late gets at once from the publisher's history (depth 10).
    first = SAMPLES - len(states.received)
    assert first < SAMPLES / 2
    skip = 10 if first else 0
    check_timing(states.received[skip:], 1.0, first + skip)
    labels.wait_for(1)
    assert clock.received


def test_publisher_qos_follows_the_recorded_offers(bag):
    assert publisher_qos([QOS_RELIABLE]) == (True, False, 10)
    assert publisher_qos([QOS_LATCHED]) == (True, True, 1)
    assert publisher_qos([QOS_RELIABLE, QOS_SENSOR_DATA]) == (False, False, 10)
    assert publisher_qos([]) == (True, False, 10)
    playlist = load_playlist(bag)
    assert playlist.topics[DEMO_INFO_TOPIC].transient_local
    assert not playlist.topics[JOINT_STATES_TOPIC].transient_local
    assert len(playlist) == SAMPLES + 1 and playlist.span == pytest.approx(399 / RATE_HZ)
    offsets = playlist.offsets(2.0)
    np.testing.assert_allclose(offsets[:-1], np.arange(SAMPLES) / RATE_HZ / 2, atol=1e-6)
    assert not playlist.offsets(0.0).any()
    with pytest.raises(ValueError, match="rate"):
        playlist.offsets(float("nan"))
