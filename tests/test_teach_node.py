"""The teach node over DDS: kinesthetic and skeleton takes, teach_ctl, the prompt, bad input.

Every test starts its own teach node under its own name and feeds it on its own topic, so that
a node of an earlier test still in the graph cannot answer for it.
"""
import itertools
import math
import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from geometry_msgs.msg import Point
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from lff_common.processes import ros2_run
from lff_msgs.msg import Skeleton
from lff_msgs.srv import LabelDemo, StartDemo, StopDemo
from lff_common.bags import (DEMO_INFO_TOPIC, JOINT_STATES_TOPIC, PARTIAL_SUFFIX, SKELETON_TOPIC,
                             BagError, BagRecorder, DemoInfoData, JointStates, SkeletonFrame,
                             joint_state_message, read_bag, read_demo_bag, write_demo_bag)
from lff_teach.teach_prompt import Command, parse_command
from lff_teach.teach_session import NAO_ARM_JOINTS, nao_arm_angles, new_bag_path
from lff_teach.refinement import NAO_RIGHT_ARM_LIMITS, refine_skeleton_throw
from lff_teach.skeleton import track_right_arm
from lff_teach.synthetic_skeleton import sparse_throws, throw_over_head

JOINTS = ["wam/base_yaw_joint", "wam/shoulder_pitch_joint", "wam/wrist_pitch_joint"]
CHOSEN = [JOINTS[2], JOINTS[0]]  # not the message order: the bag must keep this order
STATE_RATE = 300.0  # Hz
SEED = 7
_names = itertools.count()


def unique(prefix):
    return f"{prefix}_{os.getpid()}_{next(_names)}"


def position(k, column):
    """The value the test publishes for sample k of joint column (rad)."""
    return 0.001 * k * (column + 1) - column


class StatePublisher:
    """JointState of JOINTS at STATE_RATE in a thread; sample k carries position(k, j) and the
    stamp k / STATE_RATE. ``qos``: the publisher's (reliable by default)."""

    def __init__(self, ros, topic, qos=10):
        self.pub = ros.publisher(JointState, topic, qos, wait_for_subscribers=1)
        self.count = 0
        self._cond = threading.Condition()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        start = time.perf_counter()
        for k in itertools.count():
            if self._stop.is_set():
                return
            delay = start + k / STATE_RATE - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
            msg = JointState(name=list(JOINTS),
                             position=[position(k, j) for j in range(len(JOINTS))])
            msg.header.stamp.sec, ns = divmod(round(k / STATE_RATE * 1e9), 1_000_000_000)
            msg.header.stamp.nanosec = ns
            self.pub.publish(msg)
            with self._cond:
                self.count = k + 1
                self._cond.notify_all()

    def wait_more(self, n, timeout=20.0):
        """Return once n more samples than now have been published."""
        with self._cond:
            target = self.count + n
            assert self._cond.wait_for(lambda: self.count >= target, timeout)

    def close(self):
        self._stop.set()
        self._thread.join()


@pytest.fixture
def states(ros):
    publishers = []

    def start(topic, qos=10):
        publisher = StatePublisher(ros, topic, qos)
        publishers.append(publisher)
        return publisher
    yield start
    for publisher in publishers:
        publisher.close()


def answered(ros, name):
    """Wait for a reply of the new node ``name``: a new participant can be seen (and its
    subscriptions matched by our publishers) before it has matched our endpoints; once it
    answers a service call, discovery has gone both ways."""
    client = ros.client(StopDemo, f"/{name}/stop")
    assert "not recording" in ros.call(client, StopDemo.Request()).message


class Teach:
    """A teach node started for one test, with clients for its services."""

    def __init__(self, ros, launch, tmp_path, **params):
        self.ros = ros
        self.name = unique("teach")
        self.topic = f"/{self.name}/in"
        self.output_dir = params.pop("output_dir", tmp_path / "demos")
        params.setdefault("state_topic", self.topic)
        params.setdefault("skeleton_topic", self.topic)
        self.proc = launch.run("lff_teach", "teach", name=self.name,
                               params={"output_dir": str(self.output_dir), **params},
                               remaps={"__node": self.name}, wait_node=self.name)
        self._clients = {}
        answered(ros, self.name)

    def call(self, srv_type, service, **fields):
        if service not in self._clients:
            self._clients[service] = self.ros.client(srv_type, f"/{self.name}/{service}")
        return self.ros.call(self._clients[service], srv_type.Request(**fields))

    def start(self, **fields):
        return self.call(StartDemo, "start", **fields)

    def stop(self, **fields):
        return self.call(StopDemo, "stop", **fields)

    def label(self, **fields):
        fields.setdefault("reward", math.nan)
        return self.call(LabelDemo, "label", **fields)


def mcap_messages(bag):
    """Every message of the bag's MCAP file decoded by mcap_ros2: topic -> [(log ns, msg)]."""
    (path,) = Path(bag).glob("*.mcap")
    out = {}
    with path.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
            out.setdefault(channel.topic, []).append((message.log_time, decoded))
    return out


def sample_indices(stamps):
    return np.rint(np.asarray(stamps) * STATE_RATE).astype(int)


def check_recorded_states(path, samples, joints):
    """The bag holds a gap-free run of the published samples, read alike by both readers."""
    demo = read_demo_bag(path)
    stamps, positions = demo.select(joints)
    k = sample_indices(stamps)
    assert len(k) == samples >= 100
    np.testing.assert_array_equal(np.diff(k), 1)  # every sample between the first and the last
    columns = [JOINTS.index(joint) for joint in joints]
    np.testing.assert_allclose(positions, [[position(i, c) for c in columns] for i in k])
    independent = mcap_messages(path)[JOINT_STATES_TOPIC]
    assert [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for _, m in independent] == \
        pytest.approx(stamps.tolist())
    for (_, message), row in zip(independent, k):
        assert list(message.name) == JOINTS
        np.testing.assert_allclose(message.position, [position(row, c) for c in range(3)])
    return demo


def test_kinesthetic_take_round_trip_and_relabel(ros, launch, states, tmp_path):
    teach = Teach(ros, launch, tmp_path, joints=CHOSEN, task="flipup", demonstrator="alice")
    stop = teach.stop()
    assert not stop.ok and "not recording" in stop.message

    publisher = states(teach.topic)
    start = teach.start(label="failure", failure_mode="too_little", note="too soft")
    assert start.ok, start.message
    path = Path(start.bag_path)
    assert path.parent == teach.output_dir and path.name.startswith("flipup_")
    again = teach.start(task="flipup")
    assert not again.ok and "already recording" in again.message
    publisher.wait_more(150)
    reply = teach.stop()
    assert reply.ok, reply.message
    assert reply.bag_path == str(path)
    assert str(path) in reply.message and f"{reply.samples} samples" in reply.message
    assert sorted(p.name for p in teach.output_dir.iterdir()) == [path.name]  # no .partial
    log_times = [t for t, _ in mcap_messages(path)[JOINT_STATES_TOPIC]]
    assert reply.duration == pytest.approx((log_times[-1] - log_times[0]) * 1e-9, abs=1e-9)

    demo = check_recorded_states(path, reply.samples, CHOSEN)
    assert demo.info.joints == tuple(CHOSEN)
    assert (demo.info.task, demo.info.robot, demo.info.kind) == ("flipup", "wam", "kinesthetic")
    assert (demo.info.labelled, demo.info.success, demo.info.failure_mode) == \
        (True, False, "too_little")
    assert (demo.info.demonstrator, demo.info.note) == ("alice", "too soft")
    (_, label), = mcap_messages(path)[DEMO_INFO_TOPIC]
    assert (label.labelled, label.success, label.failure_mode) == (True, False, "too_little")

    relabel = teach.label(success=True, reward=1.0)  # empty bag_path: the last bag
    assert relabel.ok, relabel.message
    info = read_demo_bag(path).info
    assert (info.labelled, info.success, info.failure_mode, info.reward) == (True, True, "", 1.0)
    assert info.note == "too soft"
    check_recorded_states(path, reply.samples, CHOSEN)
    bad = teach.label(success=True, failure_mode="too_much")
    assert not bad.ok and "failure_mode" in bad.message
    assert read_demo_bag(path).info == info


def subscription_reliabilities(ros, teach):
    """The reliability of each subscription the teach node has on its state topic, as the
    test's node sees the graph."""
    return [info.qos_profile.reliability
            for info in ros.node.get_subscriptions_info_by_topic(teach.topic)
            if info.node_name == teach.name]


@pytest.mark.parametrize("reliability, why", [
    (ReliabilityPolicy.RELIABLE, "reliable: 1 publisher, all reliable"),
    (ReliabilityPolicy.BEST_EFFORT, "best effort: 1 publisher, 1 best effort")],
    ids=["reliable", "best_effort"])
def test_a_take_is_recorded_reliably_when_every_publisher_offers_it(ros, launch, states,
                                                                    tmp_path, reliability, why):
    teach = Teach(ros, launch, tmp_path, task="flipup")  # started before its publisher
    publisher = states(teach.topic, QoSProfile(depth=10, reliability=reliability))
    # It chooses between takes (within a second); the graph shows the subscription made anew
    # once discovery brings it here.
    ros.wait_until(lambda: f"recording {teach.topic} {why}" in teach.proc.log_text(), 20.0,
                   f"the teach node's log line on its choice ({why})")
    ros.wait_until(lambda: subscription_reliabilities(ros, teach) == [reliability], 20.0,
                   f"the teach node's one {reliability.name} subscription on {teach.topic}")
    start = teach.start()
    assert start.ok, start.message
    publisher.wait_more(150)
    reply = teach.stop()
    assert reply.ok, reply.message
    if reliability == ReliabilityPolicy.RELIABLE:
        check_recorded_states(reply.bag_path, reply.samples, JOINTS)
    else:  # best effort may lose a sample under load: what is there is what was published
        stamps, positions = read_demo_bag(reply.bag_path).select(JOINTS)
        k = sample_indices(stamps)
        assert len(k) == reply.samples >= 100 and np.all(np.diff(k) >= 1)
        np.testing.assert_allclose(positions, [[position(i, c) for c in range(3)] for i in k])


def state_message(k):
    """Sample k as StatePublisher publishes it (stamp k / STATE_RATE)."""
    msg = JointState(name=list(JOINTS), position=[position(k, j) for j in range(len(JOINTS))])
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_of(k), 1_000_000_000)
    return msg


def stamp_of(k):
    return round(k / STATE_RATE * 1e9)


def test_a_take_holds_exactly_the_states_between_its_start_and_end_stamps(ros, launch,
                                                                          tmp_path):
    """The node takes a request before the states still queued for it: the take's bounds are
    the stamps StartDemo and StopDemo give, not the moments it handles them."""
    teach = Teach(ros, launch, tmp_path, task="flipup", stop_timeout=1.0)
    # Reliable with a history holding every burst: nothing is lost on the way, so what the bag
    # lacks or has in excess is the teach node's doing. Bursts start only once the node
    # listens reliably (it re-subscribes between takes when the publishers change).
    reliable = ReliabilityPolicy.RELIABLE
    publisher = ros.publisher(JointState, teach.topic,
                              QoSProfile(depth=1000, reliability=reliable))
    ros.wait_until(lambda: subscription_reliabilities(ros, teach) == [reliable], 20.0,
                   f"the teach node's one reliable subscription on {teach.topic}")
    ros.wait_until(lambda: publisher.get_subscription_count() == 1, 20.0,
                   "the reliable subscription matched")
    for k in range(40):  # the trial before's states, queued when the take starts
        publisher.publish(state_message(k))
    assert teach.start(from_stamp_ns=stamp_of(40)).ok
    for k in (40, 40, *range(41, 200)):  # the start state re-published, then the take
        publisher.publish(state_message(k))
    stop = teach.stop(until_stamp_ns=stamp_of(199))  # the last states still queued
    assert stop.ok and stop.samples == 160, stop.message
    stamps, positions = read_demo_bag(stop.bag_path).select(JOINTS)
    assert sample_indices(stamps).tolist() == list(range(40, 200))
    np.testing.assert_allclose(positions, [[position(k, c) for c in range(3)]
                                           for k in range(40, 200)])
    # An end state that never comes: the stop waits stop_timeout, keeps the take, says so.
    assert teach.start(from_stamp_ns=stamp_of(300)).ok
    for k in range(300, 350):
        publisher.publish(state_message(k))
    stop = teach.stop(until_stamp_ns=stamp_of(400))
    assert not stop.ok and "the take is incomplete" in stop.message, stop.message
    assert f"its last state (stamped {stamp_of(400)} ns) is not in" in stop.message
    assert stop.samples == 50 and len(read_demo_bag(stop.bag_path).select(JOINTS)[0]) == 50
    # A start state that never came (the take begins one period late), and a gap.
    assert teach.start(from_stamp_ns=stamp_of(500)).ok
    for k in (*range(501, 520), *range(530, 540)):
        publisher.publish(state_message(k))
    stop = teach.stop(until_stamp_ns=stamp_of(539))
    assert not stop.ok and f"its first state (stamped {stamp_of(500)} ns) is not in" in \
        stop.message and "the recording lost 10 joint state(s)" in stop.message, stop.message


def teach_ctl(node, *args):
    command = ros2_run("lff_teach", "teach_ctl", extra=(*args, "--node", f"/{node}"))
    return subprocess.run(command, capture_output=True, text=True, timeout=60)


def test_teach_ctl_from_the_shell(ros, launch, states, tmp_path):
    teach = Teach(ros, launch, tmp_path)  # joints: every joint of the messages
    publisher = states(teach.topic)
    start = teach_ctl(teach.name, "start", "--task", "flipup", "--label", "failure",
                      "--failure-mode", "too_little")
    assert start.returncode == 0, start.stdout + start.stderr
    assert "ok: True" in start.stdout
    publisher.wait_more(150)
    stop = teach_ctl(teach.name, "stop")
    assert stop.returncode == 0, stop.stdout + stop.stderr
    fields = dict(line.split(": ", 1) for line in stop.stdout.splitlines())
    path, samples = Path(fields["bag_path"]), int(fields["samples"])
    assert float(fields["duration"]) > 0 and "samples" in fields["message"]
    demo = check_recorded_states(path, samples, JOINTS)
    assert demo.info.joints == tuple(JOINTS)
    assert (demo.info.success, demo.info.failure_mode) == (False, "too_little")

    label = teach_ctl(teach.name, "label", "--success", "--bag", str(path), "--note", "redone")
    assert label.returncode == 0, label.stdout + label.stderr
    info = read_demo_bag(path).info
    assert (info.success, info.failure_mode, info.note) == (True, "", "redone")
    assert math.isnan(info.reward)
    again = teach_ctl(teach.name, "stop")
    assert again.returncode == 1 and "not recording" in again.stdout


def test_bad_requests_keep_the_node_up_and_leave_no_bag(ros, launch, states, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    unwritable = Teach(ros, launch, tmp_path, output_dir=blocker / "demos", task="flipup")
    reply = unwritable.start()
    assert not reply.ok and str(blocker) in reply.message and "cannot" in reply.message
    assert not unwritable.stop().ok  # still answering, and not recording
    assert blocker.read_text() == "not a directory"

    teach = Teach(ros, launch, tmp_path, joints=["wam/elbow_joint"])
    assert "task" in teach.start().message  # no task anywhere
    assert not teach.start(task="../up").ok
    refused = teach.start(task="flipup", label="maybe")
    assert not refused.ok and "label" in refused.message
    assert not teach.start(task="flipup", label="success", failure_mode="too_much").ok
    nothing = teach.label(success=True)
    assert not nothing.ok and "nothing recorded" in nothing.message

    assert teach.start(task="flipup").ok  # nobody publishes yet
    quiet = teach.stop()
    assert not quiet.ok and "no " in quiet.message and "nothing kept" in quiet.message
    publisher = states(teach.topic)
    assert teach.start(task="flipup").ok
    publisher.wait_more(30)
    missing = teach.stop()
    assert not missing.ok and "wam/elbow_joint" in missing.message
    assert "nothing kept" in missing.message
    assert list(teach.output_dir.iterdir()) == []
    assert unwritable.proc.running() and teach.proc.running()


def test_invalid_parameters_end_the_node_with_status_2(ros, launch, tmp_path):
    cases = {"mode": ({"mode": "mocap"}, "mode must be one of kinesthetic, skeleton"),
             "angles": ({"start_angle": 0.4}, "end_angle < start_angle"),
             # a throw range the NAO's shoulder cannot reach
             "limits": ({"target_min": -2.5}, "inside its limits [-2.08567, 2.08567]"),
             "type": ({"interactive": "yes"}, "interactive")}
    procs = {case: launch.run("lff_teach", "teach", name=unique(case), params=params)
             for case, (params, _) in cases.items()}
    for case, (_, expected) in cases.items():
        ros.wait_until(lambda: not procs[case].running(), 30.0, f"teach ({case}) to exit")
        assert procs[case].poll() == 2
        assert "cannot start" in procs[case].log_text()
        assert expected in procs[case].log_text()


def test_a_killed_recording_leaves_no_complete_looking_bag(ros, launch, states, tmp_path):
    teach = Teach(ros, launch, tmp_path, task="flipup")
    publisher = states(teach.topic)
    path = Path(teach.start().bag_path)
    publisher.wait_more(60)
    teach.proc.signal_group(signal.SIGKILL)
    teach.proc.popen.wait(10)
    assert [p.name for p in teach.output_dir.iterdir()] == [path.name + PARTIAL_SUFFIX]
    assert not (path.with_name(path.name + PARTIAL_SUFFIX) / "metadata.yaml").exists()
    with pytest.raises(BagError, match="does not exist"):
        read_demo_bag(path)


def stamped(frames, base=100.0):
    """The frames shifted by ``base`` s (a zero stamp reads as "no stamp"), with a lost elbow
    (NaN), a low-confidence hand and a frame without its hand early in the throw."""
    out = []
    for k, frame in enumerate(frames):
        names, positions, confidence = list(frame.joint_names), frame.positions.copy(), \
            frame.confidence.copy()
        if k == 3 and "right_elbow" in names:
            positions[names.index("right_elbow")] = np.nan
        if k == 6 and "right_hand" in names:
            confidence[names.index("right_hand")] = 0.2
        if k == 9 and "right_hand" in names:
            keep = [i for i, name in enumerate(names) if name != "right_hand"]
            names, positions, confidence = ([names[i] for i in keep], positions[keep],
                                            confidence[keep])
        out.append(SkeletonFrame(stamp=base + frame.stamp, joint_names=tuple(names),
                                 positions=positions, confidence=confidence))
    return out


def publish_throw(publisher, frames):
    """Publish the frames at their own pace (30 fps, skipped frames leave gaps)."""
    start = time.perf_counter()
    for frame in frames:
        delay = start + frame.stamp - frames[0].stamp - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
        msg = Skeleton(joint_names=list(frame.joint_names),
                       positions=[Point(x=float(x), y=float(y), z=float(z))
                                  for x, y, z in frame.positions],
                       confidence=frame.confidence.astype(np.float32).tolist())
        msg.header.stamp.sec, ns = divmod(round(frame.stamp * 1e9), 1_000_000_000)
        msg.header.stamp.nanosec = ns
        publisher.publish(msg)


def test_skeleton_throw_is_mapped_refined_and_recorded(ros, launch, tmp_path):
    teach = Teach(ros, launch, tmp_path, mode="skeleton", task="nao_basket")
    view = ros.subscribe(JointState, f"/{teach.name}/nao_joint_states", 50,
                         wait_for_publishers=1)
    publisher = ros.publisher(Skeleton, teach.topic, 50, wait_for_subscribers=1)
    sparse = sorted(sparse_throws(seed=SEED))
    actor, repetition = next((a, r) for a in range(12) for r in range(3) if (a, r) not in sparse)
    frames = stamped(throw_over_head(actor, repetition, seed=SEED))
    track = track_right_arm(frames)
    assert track.dropped["non-finite position"] >= 1 and track.dropped["low confidence"] >= 1
    assert track.dropped["missing joint"] >= 1

    assert teach.start(label="failure", failure_mode="short").ok
    publish_throw(publisher, frames)
    view.wait_for(track.n_kept)
    reply = teach.stop()
    assert reply.ok, reply.message
    dropped = track.n_frames - track.n_kept
    assert f"{dropped} of {len(frames)} frames dropped" in reply.message
    for reason, n in track.dropped.items():
        assert (f"{reason} {n}" in reply.message) == (n > 0)

    shown = view.messages
    assert len(shown) == track.n_kept
    assert all(list(m.name) == ["RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll"]
               for m in shown)
    # RElbowRoll of the view is the angle between upper arm and forearm, straight arm 0
    first = frames[int(np.flatnonzero(track.kept)[0])]
    joint = {name: first.positions[i] for i, name in enumerate(first.joint_names)}
    upper, fore = joint["right_elbow"] - joint["right_shoulder"], \
        joint["right_hand"] - joint["right_elbow"]
    bend = math.acos(np.dot(upper, fore) / np.linalg.norm(upper) / np.linalg.norm(fore))
    assert shown[0].position[3] == pytest.approx(bend, abs=1e-9)

    demo = read_demo_bag(reply.bag_path)
    lower, upper_limit = NAO_RIGHT_ARM_LIMITS["RShoulderPitch"]
    stamps, pitch = demo.select(["RShoulderPitch"])
    assert demo.joint_states.names == ["RShoulderPitch"] and len(stamps) == reply.samples
    np.testing.assert_allclose(np.diff(stamps), 1 / 30, atol=1e-6)
    assert pitch.min() == pytest.approx(lower) and pitch.max() == pytest.approx(upper_limit)
    assert np.all((pitch >= lower) & (pitch <= upper_limit))
    reference = refine_skeleton_throw(frames)
    np.testing.assert_allclose(stamps, reference.stamps, atol=1e-6)
    np.testing.assert_allclose(pitch[:, 0], reference.shoulder_pitch, atol=1e-6)
    assert reply.duration == pytest.approx(stamps[-1] - stamps[0])
    assert len(demo.skeleton) == len(frames)  # raw, the dropped frames too
    assert np.isnan(demo.skeleton[3].positions).any()
    assert len(demo.other["/teach/mapped_joints"]) == track.n_kept
    info = demo.info
    assert (info.task, info.robot, info.kind, info.joints) == \
        ("nao_basket", "nao", "skeleton", ("RShoulderPitch",))
    assert (info.labelled, info.success, info.failure_mode) == (True, False, "short")
    assert f"{dropped} of {len(frames)} frames dropped" in info.note

    # a throw whose forearm the tracker loses in the extension: kept, but not for the learner
    rejected = stamped(throw_over_head(*sparse[0], seed=SEED))
    assert teach.start().ok
    view.clear()
    publish_throw(publisher, rejected)
    view.wait_for(track_right_arm(rejected).n_kept)
    refused = teach.stop()
    assert not refused.ok and "too sparse" in refused.message
    with pytest.raises(BagError, match=f"no messages on {JOINT_STATES_TOPIC}"):
        read_demo_bag(refused.bag_path)
    contents = read_bag(refused.bag_path)
    assert len(contents.messages[SKELETON_TOPIC]) == len(rejected)
    (_, note), = contents.messages[DEMO_INFO_TOPIC]
    assert "rejected" in note.note and "too sparse" in note.note and not note.labelled
    assert sorted(p.name for p in teach.output_dir.iterdir()) == sorted(
        [Path(reply.bag_path).name, Path(refused.bag_path).name])


class Interactive:
    """A teach node with its stdin on a pipe and its output collected."""

    def __init__(self, command):
        self.proc = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True,
                                     start_new_session=True)
        self.output = ""
        self._cond = threading.Condition()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in iter(self.proc.stdout.readline, ""):
            with self._cond:
                self.output += line
                self._cond.notify_all()

    def send(self, line, expect, timeout=20.0):
        """Write a line and wait until ``expect`` appears in what follows."""
        with self._cond:
            seen = len(self.output)
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()
        with self._cond:
            found = self._cond.wait_for(lambda: expect in self.output[seen:], timeout)
            assert found, f"no {expect!r} after {line!r}; output:\n{self.output}"
            return self.output[seen:]

    def close(self):
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
        self.proc.wait(10)


def test_interactive_prompt(ros, states, tmp_path):
    name = unique("teach")
    topic = f"/{name}/in"
    node = Interactive(ros2_run("lff_teach", "teach", params={
        "interactive": True, "task": "flipup", "state_topic": topic,
        "output_dir": str(tmp_path / "demos")}, remaps={"__node": name}))
    try:
        answered(ros, name)
        publisher = states(topic)
        node.send("h", "q")
        assert "unknown command" in node.send("z", "unknown command")
        node.send("s failure too_little", "recording kinesthetic")
        publisher.wait_more(120)
        stopped = node.send("x", "samples")
        (path,) = (tmp_path / "demos").iterdir()
        assert str(path) in stopped
        node.send("l success", "labelled")
        assert read_demo_bag(path).info.success
        node.send("q", "")
        assert node.proc.wait(20) == 0
    finally:
        node.close()


@pytest.mark.parametrize("line, command", [
    ("s", Command("start")),
    ("  S failure too_little ", Command("start", "failure", "too_little")),
    ("x", Command("stop")),
    ("l success", Command("label", "success")),
    ("l failure short", Command("label", "failure", "short")),
    ("q", Command("quit")),
    ("", Command("")),
])
def test_prompt_commands(line, command):
    assert parse_command(line) == command


@pytest.mark.parametrize("line, message", [
    ("y", "unknown command"), ("l", "needs success or failure"), ("l maybe", "success or failure"),
    ("l success short", "nothing"), ("s failure a b", "one failure mode"), ("x now", "no arg"),
])
def test_prompt_refuses(line, message):
    with pytest.raises(ValueError, match=message):
        parse_command(line)


def test_bag_names_never_reuse_a_bag_or_a_partial(tmp_path):
    when = time.mktime((2025, 3, 4, 5, 6, 7, 0, 0, -1))
    first = new_bag_path(tmp_path, "flipup", when)
    assert first == tmp_path / "flipup_20250304-050607_1"
    first.mkdir()
    (tmp_path / f"flipup_20250304-050607_2{PARTIAL_SUFFIX}").mkdir()  # a crashed recording
    assert new_bag_path(tmp_path, "flipup", when).name == "flipup_20250304-050607_3"


def test_nao_joints_of_hand_made_arm_poses():
    """Arm straight forward: all zero. Arm straight out to the side (the demonstrator's right
    is the sensor's +x): RShoulderRoll -pi/2, NAO's outward roll. Forearm bent up at 90 deg
    from a forward arm: RElbowRoll pi/2."""
    neck, shoulder = np.zeros(3), np.array([0.2, 0.0, 0.0])
    poses = {  # elbow, hand -> RShoulderPitch, RShoulderRoll, RElbowRoll
        "forward": ([0.2, 0.0, -0.3], [0.2, 0.0, -0.6], (0.0, 0.0, 0.0)),
        "sideways": ([0.5, 0.0, 0.0], [0.8, 0.0, 0.0], (0.0, -math.pi / 2, 0.0)),
        "bent up": ([0.2, 0.0, -0.3], [0.2, 0.3, -0.3], (0.0, 0.0, math.pi / 2)),
    }
    for name, (elbow, hand, (pitch, roll, elbow_roll)) in poses.items():
        frame = SkeletonFrame(stamp=1.0, joint_names=("neck", "right_shoulder", "right_elbow",
                                                      "right_hand"),
                              positions=np.array([neck, shoulder, elbow, hand]),
                              confidence=np.ones(4))
        angles = dict(zip(NAO_ARM_JOINTS, nao_arm_angles(track_right_arm([frame]).angles)[0]))
        assert angles["RShoulderPitch"] == pytest.approx(pitch, abs=1e-12), name
        assert angles["RShoulderRoll"] == pytest.approx(roll, abs=1e-12), name
        assert angles["RElbowRoll"] == pytest.approx(elbow_roll, abs=1e-12), name


def test_label_rewrites_only_bags_under_its_own_output_dir(ros, launch, tmp_path):
    teach = Teach(ros, launch, tmp_path, task="flipup")
    teach.output_dir.mkdir(parents=True, exist_ok=True)
    states = JointStates(names=["a"], stamps=np.arange(5) * 0.002, positions=np.zeros((5, 1)))
    info = DemoInfoData(task="flipup", robot="wam", joints=("a",), labelled=True,
                        success=False, failure_mode="too_little", reward=0.3)
    shipped = write_demo_bag(tmp_path / "shipped" / "too_little", states, info)
    before = read_demo_bag(shipped).info
    for path in (shipped, teach.output_dir / ".." / "shipped" / "too_little",
                 teach.output_dir):
        refused = teach.label(bag_path=str(path), success=True, reward=1.0)
        assert not refused.ok and "not a bag under this node's output_dir" in refused.message
    assert read_demo_bag(shipped).info == before
    # a plain bag (no /lff/demo_info) under its directory is labelled
    with BagRecorder(teach.output_dir / "plain") as bag:
        bag.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState")
        for k in range(5):
            bag.write_message(JOINT_STATES_TOPIC, k + 1, joint_state_message(["a", "b"],
                                                                             [0.1 * k, 0.0]))
    plain = teach.label(bag_path=str(teach.output_dir / "plain"), success=False,
                        failure_mode="too_much")
    assert plain.ok, plain.message
    labelled = read_demo_bag(teach.output_dir / "plain").info
    assert (labelled.failure_mode, labelled.joints, labelled.task) == ("too_much", ("a", "b"),
                                                                      "unknown")
