"""Record -> read back: our reader, an independent reader (mcap + mcap-ros2-support), bags
written by other writers (mcap_ros2, rclpy's serialiser), and the metadata ros2 bag needs."""
import math
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from ruamel.yaml import YAML

from lff_common.bags import (DEMO_INFO_TOPIC, JOINT_STATES_TOPIC, QOS_LATCHED, SKELETON_TOPIC,
                            BagError, BagRecorder, DemoInfoData, JointStates,
                            joint_state_message, read_bag, read_demo_bag,
                            rewrite_demo_info, trial_outcome_data, write_demo_bag)


def mcap_messages(bag):
    """Every message of the bag's MCAP file decoded by mcap_ros2: topic -> [(log ns, msg)]."""
    (path,) = Path(bag).glob("*.mcap")
    out = {}
    with path.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
            out.setdefault(channel.topic, []).append((message.log_time, decoded))
    return out


def stamp_of(header):
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def test_demonstration_round_trip_with_our_reader(tmp_path, joint_states, info, skeleton_frames,
                                                  extra):
    path = write_demo_bag(tmp_path / "demo", joint_states, info,
                               skeleton_frames=skeleton_frames, extra=extra)
    demo = read_demo_bag(path)
    joints = joint_states.names
    assert demo.info == info
    assert demo.joint_states.names == joints
    np.testing.assert_allclose(demo.joint_states.stamps, joint_states.stamps, rtol=0, atol=1e-6)
    for field in ("positions", "velocities", "efforts"):
        np.testing.assert_array_equal(getattr(demo.joint_states, field),
                                      getattr(joint_states, field))
    stamps, positions = demo.select([joints[2], joints[0]])
    np.testing.assert_array_equal(positions, joint_states.positions[:, [2, 0]])
    assert len(demo.skeleton) == len(skeleton_frames)
    for got, sent in zip(demo.skeleton, skeleton_frames):
        assert got.joint_names == sent.joint_names and got.frame_id == "kinect"
        assert got.stamp == pytest.approx(sent.stamp, abs=1e-6)
        np.testing.assert_array_equal(got.positions, sent.positions)  # NaN kept where lost
        np.testing.assert_allclose(got.confidence, sent.confidence, atol=1e-7)  # float32
    assert any(np.isnan(f.positions).any() for f in skeleton_frames)
    commands = demo.other["/velocity_controller/commands"]
    assert [t for t, _ in commands] == [t for t, _ in extra["/velocity_controller/commands"]]
    np.testing.assert_array_equal(commands[5][1].data, [0.5, -5.0])
    (_, outcome), = demo.other["/lff/trial_outcome"]
    expected = trial_outcome_data(extra["/lff/trial_outcome"][0][1])
    got = trial_outcome_data(outcome)
    assert math.isnan(got.reward) and got == type(got)(**{**vars(expected), "reward": got.reward})


def test_an_independent_reader_decodes_every_value(tmp_path, joint_states, info,
                                                   skeleton_frames, extra):
    path = write_demo_bag(tmp_path / "demo", joint_states, info,
                               skeleton_frames=skeleton_frames, extra=extra)
    topics = mcap_messages(path)
    states = topics[JOINT_STATES_TOPIC]
    assert len(states) == 200
    for row, (log_time, msg) in enumerate(states):
        assert msg.name == joint_states.names
        np.testing.assert_array_equal(msg.position, joint_states.positions[row])
        np.testing.assert_array_equal(msg.velocity, joint_states.velocities[row])
        np.testing.assert_array_equal(msg.effort, joint_states.efforts[row])
        assert stamp_of(msg.header) == pytest.approx(joint_states.stamps[row], abs=1e-6)
        assert log_time == round(joint_states.stamps[row] * 1e9)
    (label_time, label), = topics[DEMO_INFO_TOPIC]
    assert label_time >= max(t for t, _ in states)  # the label comes after the data
    assert (label.task, label.robot, list(label.joints), label.labelled, label.success,
            label.failure_mode, label.reward, label.demonstrator, label.kind, label.note) == (
        info.task, info.robot, list(info.joints), True, False, "too_much", 0.25,
        "scripted-2", "kinesthetic", "over the top")
    assert stamp_of(label.header) == pytest.approx(info.stamp, abs=1e-6)
    frames = topics[SKELETON_TOPIC]
    for (_, msg), sent in zip(frames, skeleton_frames):
        assert list(msg.joint_names) == list(sent.joint_names)
        got = np.array([(p.x, p.y, p.z) for p in msg.positions]).reshape(-1, 3)
        np.testing.assert_array_equal(got, sent.positions)
        np.testing.assert_allclose(msg.confidence, sent.confidence, atol=1e-7)
    commands = topics["/velocity_controller/commands"]
    np.testing.assert_array_equal([list(m.data) for _, m in commands],
                                  [[0.1 * k, -k] for k in range(20)])
    (_, outcome), = topics["/lff/trial_outcome"]
    assert (outcome.trial_id, outcome.grade, outcome.label_source, outcome.failure_mode,
            outcome.duration.sec, outcome.duration.nanosec) == (3, -1, "human", "too_little",
                                                                 2, 750_000_000)
    assert math.isnan(outcome.reward)


def test_a_bag_written_by_mcap_ros2_reads_back(tmp_path, mcap_ros2_bag, msg_definition):
    header = {"stamp": {"sec": 5, "nanosec": 0}, "frame_id": ""}
    state = ("sensor_msgs/msg/JointState", msg_definition("sensor_msgs/msg/JointState"))
    label = ("lff_msgs/msg/DemoInfo", msg_definition("lff_msgs/msg/DemoInfo"))
    # name order changes between messages and an extra joint comes and goes
    rows = [(["b", "a"], [2.0, 1.0]), (["a", "b", "c"], [1.5, 2.5, 9.0]), (["b", "a"], [3.0, 2.0])]
    messages = [(JOINT_STATES_TOPIC, *state, 6_000_000_000 + k, {
        "header": {**header, "stamp": {"sec": 5, "nanosec": 100_000_000 * k}},
        "name": names, "position": values, "velocity": [], "effort": []})
        for k, (names, values) in enumerate(rows)]
    messages.append((DEMO_INFO_TOPIC, *label, 7_000_000_000, {
        "header": {**header, "stamp": {"sec": 7, "nanosec": 0}}, "task": "basket",
        "robot": "wam", "joints": ["a"], "labelled": True, "success": True, "failure_mode": "",
        "reward": 1.0, "demonstrator": "alice", "kind": "kinesthetic", "note": ""}))
    demo = read_demo_bag(mcap_ros2_bag(tmp_path / "foreign", messages))
    assert demo.info == DemoInfoData(task="basket", robot="wam", joints=("a",), labelled=True,
                                     success=True, reward=1.0, demonstrator="alice", stamp=7.0)
    assert demo.joint_states.names == ["b", "a"]
    assert demo.joint_states.velocities is None and demo.joint_states.efforts is None
    stamps, positions = demo.select(["a", "b"])
    np.testing.assert_allclose(stamps, [5.0, 5.1, 5.2])
    np.testing.assert_array_equal(positions, [[1.0, 2.0], [1.5, 2.5], [2.0, 3.0]])
    with pytest.raises(BagError, match=r"joints missing: c \(bag has: b, a; c is in only 1 of"):
        demo.select(["c"])


def test_metadata_is_what_ros2_bag_jazzy_reads(tmp_path, joint_states, info, type_hash):
    path = write_demo_bag(tmp_path / "demo", joint_states, info)
    meta = YAML(typ="safe").load((path / "metadata.yaml").read_text())
    bag = meta["rosbag2_bagfile_information"]
    assert bag["version"] == 9 and bag["storage_identifier"] == "mcap"
    assert bag["relative_file_paths"] == ["demo.mcap"] and (path / "demo.mcap").is_file()
    assert bag["message_count"] == 201
    assert bag["starting_time"]["nanoseconds_since_epoch"] == round(joint_states.stamps[0] * 1e9)
    topics = {t["topic_metadata"]["name"]: t for t in bag["topics_with_message_count"]}
    assert set(topics) == {JOINT_STATES_TOPIC, DEMO_INFO_TOPIC}
    infinite = {"sec": 9223372036, "nsec": 854775807}  # RMW_DURATION_INFINITE
    for name, msgtype, durability, depth, count in (
            (JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState", "volatile", 10, 200),
            (DEMO_INFO_TOPIC, "lff_msgs/msg/DemoInfo", "transient_local", 1, 1)):
        entry = topics[name]
        meta_topic = entry["topic_metadata"]
        assert entry["message_count"] == count
        assert meta_topic["type"] == msgtype and meta_topic["serialization_format"] == "cdr"
        assert meta_topic["type_description_hash"] == type_hash(msgtype)
        # version 9: a YAML list of profiles with the policies as rmw's strings
        assert meta_topic["offered_qos_profiles"] == [{
            "history": "keep_last", "depth": depth, "reliability": "reliable",
            "durability": durability, "deadline": infinite, "lifespan": infinite,
            "liveliness": "automatic", "liveliness_lease_duration": infinite,
            "avoid_ros_namespace_conventions": False}]
    with (path / "demo.mcap").open("rb") as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        assert {s.name: s.encoding for s in summary.schemas.values()} == {
            "sensor_msgs/msg/JointState": "ros2msg", "lff_msgs/msg/DemoInfo": "ros2msg"}
        assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
        assert all("offered_qos_profiles" in c.metadata for c in summary.channels.values())
        (record,) = [m for m in reader.iter_metadata() if m.name == "rosbag2"]
        assert "serialized_metadata" in record.metadata
    assert QOS_LATCHED.depth == 1


def test_raw_cdr_from_rclpy_goes_straight_into_the_bag(tmp_path):
    from lff_msgs.msg import DemoInfo
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    with BagRecorder(tmp_path / "live") as bag:
        bag.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState")
        bag.add_topic(DEMO_INFO_TOPIC, "lff_msgs/msg/DemoInfo", qos=QOS_LATCHED)
        for k in range(50):
            msg = JointState(name=["RShoulderPitch"], position=[0.01 * k], velocity=[0.3])
            msg.header.stamp.sec, msg.header.stamp.nanosec = 10, k * 20_000_000
            bag.write(JOINT_STATES_TOPIC, 10_000_000_000 + k * 20_000_000, serialize_message(msg))
        label = DemoInfo(task="nao_basket", robot="nao", joints=["RShoulderPitch"],
                         labelled=False, reward=float("nan"), demonstrator="actor-3",
                         kind="skeleton", note="synthetic")
        bag.write(DEMO_INFO_TOPIC, 11_000_000_000, serialize_message(label))
        assert bag.count(JOINT_STATES_TOPIC) == 50 and bag.count("/nothing") == 0
    demo = read_demo_bag(tmp_path / "live")
    assert demo.info.kind == "skeleton" and math.isnan(demo.info.reward)
    assert not demo.info.labelled and demo.info.joints == ("RShoulderPitch",)
    stamps, positions = demo.select(["RShoulderPitch"])
    np.testing.assert_allclose(stamps, 10.0 + 0.02 * np.arange(50), atol=1e-12)
    np.testing.assert_allclose(positions[:, 0], 0.01 * np.arange(50), atol=0)
    np.testing.assert_array_equal(demo.joint_states.velocities, np.full((50, 1), 0.3))


def test_zero_stamps_fall_back_to_log_time_and_rows_are_sorted(tmp_path):
    with BagRecorder(tmp_path / "b") as bag:
        bag.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState")
        for log_time, stamp, value in ((1_000, 3.0, 3.0), (2_000, 0.0, 0.5), (3_000, 2.0, 2.0)):
            bag.write_message(JOINT_STATES_TOPIC, log_time,
                              joint_state_message(["j"], [value], stamp=stamp))
    states = read_demo_bag(tmp_path / "b").joint_states
    np.testing.assert_allclose(states.stamps, [2e-6, 2.0, 3.0])
    np.testing.assert_array_equal(states.positions[:, 0], [0.5, 2.0, 3.0])


def test_read_bag_gives_every_topic_generically(tmp_path, joint_states, info, extra):
    path = write_demo_bag(tmp_path / "demo", joint_states, info, extra=extra)
    contents = read_bag(path, topics=["/velocity_controller/commands"])
    assert contents.topics["/velocity_controller/commands"] == "std_msgs/msg/Float64MultiArray"
    assert set(contents.topics) == {JOINT_STATES_TOPIC, DEMO_INFO_TOPIC, "/lff/trial_outcome",
                                    "/velocity_controller/commands"}
    assert list(contents.messages) == ["/velocity_controller/commands"]
    assert len(contents.on("/velocity_controller/commands")) == 20
    with pytest.raises(BagError, match="has type std_msgs/msg/Float64MultiArray, expected"):
        contents.on("/velocity_controller/commands", "sensor_msgs/msg/JointState")
    nothing = read_bag(path, topics=["/not_recorded"])
    assert nothing.messages == {} and set(nothing.topics) == set(contents.topics)
    with pytest.raises(BagError, match="no messages on /not_recorded"):
        nothing.on("/not_recorded")


def test_relabelling_rewrites_only_the_label(tmp_path, joint_states, info, skeleton_frames):
    path = write_demo_bag(tmp_path / "demo", joint_states, info,
                               skeleton_frames=skeleton_frames)
    before = mcap_messages(path)
    new = DemoInfoData(task="flipup", robot="wam", joints=(joint_states.names[1],), labelled=True,
                       success=True, reward=1.0, demonstrator="scripted-2", note="relabelled")
    assert rewrite_demo_info(path, new) == path
    after = mcap_messages(path)
    assert read_demo_bag(path).info == new
    assert len(after[DEMO_INFO_TOPIC]) == 1
    assert after[DEMO_INFO_TOPIC][0][0] == before[DEMO_INFO_TOPIC][0][0]
    for topic in (JOINT_STATES_TOPIC, SKELETON_TOPIC):
        assert [t for t, _ in after[topic]] == [t for t, _ in before[topic]]
        assert [str(m) for _, m in after[topic]] == [str(m) for _, m in before[topic]]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo"]  # no partial or old copy
    meta = YAML(typ="safe").load((path / "metadata.yaml").read_text())
    qos = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"][0]
           for t in meta["rosbag2_bagfile_information"]["topics_with_message_count"]}
    assert qos[DEMO_INFO_TOPIC]["durability"] == "transient_local"
    with pytest.raises(BagError, match="joints missing: nope"):
        rewrite_demo_info(path, DemoInfoData(task="flipup", robot="wam", joints=("nope",)))


def test_joint_states_without_velocities_read_as_none(tmp_path, info):
    states = JointStates(names=list(info.joints), stamps=np.arange(5) * 0.1,
                         positions=np.arange(10.0).reshape(5, 2))
    demo = read_demo_bag(write_demo_bag(tmp_path / "d", states, info))
    assert demo.joint_states.velocities is None and demo.joint_states.efforts is None
    np.testing.assert_array_equal(demo.joint_states.positions, states.positions)


@pytest.mark.parametrize("little_endian", [True, False])
def test_header_stamp_is_read_from_the_cdr_bytes_as_the_decoders_read_it(little_endian):
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState

    from lff_common.bags import header_stamp_ns
    from lff_common.bags.typestore import typestore

    msg = joint_state_message(["a", "b"], [0.1, 0.2], stamp=1234.000056789)
    cdr = typestore().serialize_cdr(msg, "sensor_msgs/msg/JointState",
                                    little_endian=little_endian)
    assert header_stamp_ns(cdr) == msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
    ros = JointState(name=["a"], position=[1.0])
    ros.header.stamp.sec, ros.header.stamp.nanosec = 7, 999_999_999
    assert header_stamp_ns(serialize_message(ros)) == 7_999_999_999
    with pytest.raises(ValueError, match="cannot hold a header stamp"):
        header_stamp_ns(cdr[:11])
