"""Bad bags and bad recordings: every failure is a BagError naming the file and the reason, and
no half-written bag ever sits under the final name."""
import os
import pickle
import threading
from pathlib import Path

import numpy as np
import pytest

from lff_common.bags import (DEMO_INFO_TOPIC, JOINT_STATES_TOPIC, PARTIAL_SUFFIX, BagError,
                            BagRecorder, DemoInfoData, JointStates, demo_info_message,
                            float64_multi_array_message, joint_state_message, read_bag,
                            read_demo_bag, write_demo_bag)


def good_bag(tmp_path, joint_states, info, name="demo"):
    return write_demo_bag(tmp_path / name, joint_states, info)


def test_bag_error_reads_path_colon_reason_and_pickles(tmp_path):
    error = BagError(tmp_path / "x", "no messages on /joint_states")
    assert str(error) == f"{tmp_path / 'x'}: no messages on /joint_states"
    assert isinstance(error, ValueError)
    again = pickle.loads(pickle.dumps(error))
    assert (again.path, again.reason, str(again)) == (error.path, error.reason, str(error))


@pytest.mark.parametrize("damage, reason", [
    (lambda bag: bag.with_name("elsewhere"), "does not exist"),
    (lambda bag: bag / "metadata.yaml", r"not a rosbag2 directory \(a file"),
    (lambda bag: (bag / "metadata.yaml").unlink() or bag,
     r"not a rosbag2 directory \(no metadata.yaml\)"),
    (lambda bag: (bag / "demo.mcap").unlink() or bag, "no .mcap file: demo.mcap is missing"),
    (lambda bag: (bag / "metadata.yaml").write_text("{{{ not yaml") and bag,
     "corrupt metadata.yaml"),
    (lambda bag: (bag / "metadata.yaml").write_text("rosbag2_bagfile_information: {}") and bag,
     "corrupt metadata.yaml"),
    (lambda bag: (bag / "demo.mcap").write_bytes(b"") or bag,
     "truncated or corrupt MCAP file: demo.mcap"),
    (lambda bag: (bag / "demo.mcap").write_bytes(b"not an mcap file" * 64) and bag,
     "truncated or corrupt MCAP file: demo.mcap"),
])
def test_unreadable_bags_are_named_with_the_reason(tmp_path, joint_states, info, damage, reason):
    target = damage(good_bag(tmp_path, joint_states, info))
    with pytest.raises(BagError, match=reason) as caught:
        read_demo_bag(target)
    assert str(caught.value).startswith(f"{target}: ")


def test_a_bag_truncated_to_half_is_an_error_not_a_crash_or_a_hang(tmp_path, joint_states, info):
    bag = good_bag(tmp_path, joint_states, info)
    mcap = bag / "demo.mcap"
    os.truncate(mcap, mcap.stat().st_size // 2)
    with pytest.raises(BagError, match="truncated or corrupt MCAP file: demo.mcap"):
        read_demo_bag(bag)
    with pytest.raises(BagError, match="truncated or corrupt MCAP file"):
        read_bag(bag)


def test_a_demonstration_needs_joint_states_messages(tmp_path, info):
    with BagRecorder(tmp_path / "empty") as bag:
        bag.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState")
    with pytest.raises(BagError, match=r"no messages on /joint_states \(bag has: "
                                       r"/joint_states \(0\)\)"):
        read_demo_bag(tmp_path / "empty")
    with BagRecorder(tmp_path / "label_only") as bag:
        bag.add_topic(DEMO_INFO_TOPIC, "lff_msgs/msg/DemoInfo")
        bag.write_message(DEMO_INFO_TOPIC, 1, demo_info_message(info))
    with pytest.raises(BagError, match="no messages on /joint_states"):
        read_demo_bag(tmp_path / "label_only")


def test_well_known_topics_with_the_wrong_type_are_refused(tmp_path):
    with BagRecorder(tmp_path / "wrong") as bag:
        bag.add_topic(JOINT_STATES_TOPIC, "std_msgs/msg/Float64MultiArray")
        bag.write_message(JOINT_STATES_TOPIC, 1, float64_multi_array_message([1.0]))
    for read in (read_bag, read_demo_bag):
        with pytest.raises(BagError, match="topic /joint_states has type std_msgs/msg/"
                                           "Float64MultiArray, expected sensor_msgs/msg/"
                                           "JointState"):
            read(tmp_path / "wrong")


def raw_joint_state(names, positions, velocities=()):
    """A JointState whose arrays need not agree with its names (what a buggy publisher sends)."""
    message = joint_state_message(["x"], [0.0])
    message.name = list(names)
    message.position = np.asarray(positions, dtype=float)
    message.velocity = np.asarray(velocities, dtype=float)
    return message


@pytest.mark.parametrize("message, reason", [
    (raw_joint_state(["a", "b"], [1.0]), "message 1 has 2 names but 1 position values"),
    (raw_joint_state(["a", "b"], [1.0, 2.0], [1.0]), "has 2 names but 1 velocity values"),
    (raw_joint_state(["a", "a"], [1.0, 2.0]), "message 1 repeats a joint name"),
    (raw_joint_state(["a", "b"], [np.nan, 2.0]), "message 1 has a non-finite position for a"),
    (raw_joint_state(["c"], [1.0]), "no joint is named in every /joint_states message"),
])
def test_inconsistent_joint_state_messages_are_refused(tmp_path, message, reason):
    with BagRecorder(tmp_path / "bad") as bag:
        bag.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState")
        bag.write_message(JOINT_STATES_TOPIC, 1, raw_joint_state(["a", "b"], [0.0, 0.0]))
        bag.write_message(JOINT_STATES_TOPIC, 2, message)
    with pytest.raises(BagError, match=reason):
        read_demo_bag(tmp_path / "bad")


def test_non_finite_velocities_mean_no_velocities(tmp_path):
    with BagRecorder(tmp_path / "nan_velocity") as bag:
        bag.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState")
        bag.write_message(JOINT_STATES_TOPIC, 1, raw_joint_state(["a"], [0.0], [np.nan]))
    assert read_demo_bag(tmp_path / "nan_velocity").joint_states.velocities is None


def test_an_invalid_label_is_refused(tmp_path, joint_states, info):
    label = demo_info_message(info)
    label.kind = "telepathy"
    with BagRecorder(tmp_path / "bad_label") as bag:
        bag.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState")
        bag.write_message(JOINT_STATES_TOPIC, 1, joint_state_message(["a"], [0.0]))
        bag.add_topic(DEMO_INFO_TOPIC, "lff_msgs/msg/DemoInfo")
        bag.write_message(DEMO_INFO_TOPIC, 2, label)
    with pytest.raises(BagError, match="invalid /lff/demo_info message: kind must be one of"):
        read_demo_bag(tmp_path / "bad_label")


def test_a_bag_without_a_label_reads_with_info_none(tmp_path):
    with BagRecorder(tmp_path / "unlabelled") as bag:
        bag.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState")
        bag.write_message(JOINT_STATES_TOPIC, 1, joint_state_message(["a"], [0.0]))
    assert read_demo_bag(tmp_path / "unlabelled").info is None


def test_the_final_name_appears_only_when_the_bag_is_closed(tmp_path):
    final = tmp_path / "rec"
    bag = BagRecorder(final)
    bag.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState")
    bag.write_message(JOINT_STATES_TOPIC, 1, joint_state_message(["a"], [0.0]))
    assert not final.exists()
    partial = tmp_path / f"rec{PARTIAL_SUFFIX}"
    assert partial.is_dir() and not (partial / "metadata.yaml").exists()
    with pytest.raises(BagError, match=r"not a rosbag2 directory \(no metadata.yaml\)"):
        read_demo_bag(partial)
    assert bag.close() == final
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rec"]
    assert read_demo_bag(final).joint_states.names == ["a"]


def test_an_exception_while_recording_leaves_nothing_behind(tmp_path):
    with pytest.raises(RuntimeError, match="node died"):
        with BagRecorder(tmp_path / "crash") as bag:
            bag.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState")
            bag.write_message(JOINT_STATES_TOPIC, 1, joint_state_message(["a"], [0.0]))
            raise RuntimeError("node died")
    assert list(tmp_path.iterdir()) == []
    bag = BagRecorder(tmp_path / "dropped")
    bag.abort()
    bag.abort()
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(BagError, match="the recorder is aborted"):
        bag.write(JOINT_STATES_TOPIC, 1, b"\x00\x01\x00\x00")


def test_existing_bags_are_kept_unless_overwrite(tmp_path, joint_states, info):
    bag = good_bag(tmp_path, joint_states, info)
    with pytest.raises(BagError, match=r"already exists \(pass overwrite=True"):
        BagRecorder(bag)
    with pytest.raises(BagError, match="already exists"):
        good_bag(tmp_path, joint_states, info)
    replacement = JointStates(names=list(info.joints), stamps=[0.0], positions=[[1.0, 2.0]])
    write_demo_bag(bag, replacement, info, overwrite=True)
    np.testing.assert_array_equal(read_demo_bag(bag).joint_states.positions, [[1.0, 2.0]])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo"]


def test_a_stale_partial_is_in_the_way_until_overwrite(tmp_path):
    (tmp_path / f"rec{PARTIAL_SUFFIX}").mkdir()
    with pytest.raises(BagError, match="a partial recording is in the way") as caught:
        BagRecorder(tmp_path / "rec")
    assert caught.value.path == tmp_path / f"rec{PARTIAL_SUFFIX}"
    BagRecorder(tmp_path / "rec", overwrite=True).abort()
    assert list(tmp_path.iterdir()) == []


def test_an_unwritable_directory_is_named(tmp_path):
    blocker = tmp_path / "not_a_dir"
    blocker.write_text("a file where a directory should be")
    with pytest.raises(BagError, match="cannot create the bag directory") as caught:
        BagRecorder(blocker / "sub" / "rec")
    assert caught.value.path == blocker / "sub"


@pytest.mark.parametrize("call, reason", [
    (lambda bag: bag.add_topic("joint_states", "sensor_msgs/msg/JointState"),
     "absolute ROS name"),
    (lambda bag: bag.add_topic("/x", "no_pkg/msg/Nothing"), "unknown message type"),
    (lambda bag: bag.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState"),
     "added already"),
    (lambda bag: bag.write("/y", 0, b"\x00\x01\x00\x00"), "was not added"),
    (lambda bag: bag.write(JOINT_STATES_TOPIC, -5, b"\x00\x01\x00\x00"), "timestamp_ns"),
    (lambda bag: bag.write(JOINT_STATES_TOPIC, 0, "text"), "must be CDR bytes"),
    (lambda bag: bag.write_message(JOINT_STATES_TOPIC, 0, float64_multi_array_message([1.0])),
     "has type sensor_msgs/msg/JointState, got a std_msgs/msg/Float64MultiArray"),
    (lambda bag: bag.add_topic("/z", "sensor_msgs/msg/JointState", qos="reliable"),
     "qos must be"),
])
def test_recorder_misuse_is_refused(tmp_path, call, reason):
    with BagRecorder(tmp_path / "rec") as bag:
        bag.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState")
        with pytest.raises(BagError, match=reason):
            call(bag)
    with pytest.raises(BagError, match="the recorder is closed"):
        bag.close()


def test_writers_on_several_threads_lose_nothing(tmp_path):
    with BagRecorder(tmp_path / "threads") as bag:
        bag.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState")
        bag.add_topic("/commands", "std_msgs/msg/Float64MultiArray")

        def states():
            for k in range(300):
                bag.write_message(JOINT_STATES_TOPIC, 2 * k,
                                  joint_state_message(["a"], [k], stamp=2e-9 * k))

        def commands():
            for k in range(300):
                bag.write_message("/commands", 2 * k + 1, float64_multi_array_message([k]))

        threads = [threading.Thread(target=states), threading.Thread(target=commands)]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
    demo = read_demo_bag(tmp_path / "threads")
    np.testing.assert_array_equal(demo.joint_states.positions[:, 0], np.arange(300))
    assert [m.data[0] for _, m in demo.other["/commands"]] == list(range(300))


def test_write_demo_bag_checks_its_input(tmp_path, joint_states, info):
    other = DemoInfoData(task="flipup", robot="wam", joints=("elsewhere",))
    with pytest.raises(ValueError, match="info.joints elsewhere are not in"):
        write_demo_bag(tmp_path / "d", joint_states, other)
    with pytest.raises(ValueError, match="extra must not hold /joint_states"):
        write_demo_bag(tmp_path / "d", joint_states, info,
                            extra={JOINT_STATES_TOPIC: []})
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("fields, reason", [
    (dict(kind="video"), "kind must be one of"),
    (dict(reward=1.5), r"reward must be in \[0, 1\] or NaN"),
    (dict(success=True), "success must be False while labelled is False"),
    (dict(labelled=True, success=True, failure_mode="over"), "failure_mode must be empty"),
    (dict(joints=()), "joints must name at least one"),
    (dict(joints=("a", "a")), "must not repeat names"),
    (dict(task=""), "task must not be empty"),
    (dict(labelled=1), "labelled must be a bool"),
])
def test_demo_info_data_validates_every_field(fields, reason):
    base = dict(task="basket", robot="wam", joints=("a",))
    with pytest.raises(ValueError, match=reason):
        DemoInfoData(**{**base, **fields})


@pytest.mark.parametrize("fields, reason", [
    (dict(stamps=[]), "at least one sample"),
    (dict(stamps=[1.0, 0.5]), "must not decrease"),
    (dict(positions=[[1.0], [np.nan]]), "positions must be finite"),
    (dict(positions=[[1.0, 2.0], [3.0, 4.0]]), r"positions must have shape \(2, 1\)"),
    (dict(velocities=[[1.0]]), r"velocities must have shape \(2, 1\)"),
])
def test_joint_states_validate_their_arrays(fields, reason):
    base = dict(names=["a"], stamps=[0.0, 1.0], positions=[[1.0], [2.0]])
    with pytest.raises(ValueError, match=reason):
        JointStates(**{**base, **fields})


def label_bag(tmp_path, mcap_ros2_bag, msg_definition, text=None, hashes=None):
    """A bag holding one JointState and a DemoInfo of the given definition text."""
    header = {"stamp": {"sec": 1, "nanosec": 0}, "frame_id": ""}
    state = {"header": header, "name": ["a"], "position": [0.0], "velocity": [], "effort": []}
    label = {"header": header, "task": "basket", "robot": "wam", "joints": ["a"],
             "labelled": False, "success": False, "reward": float("nan"), "demonstrator": "",
             "kind": "kinesthetic", "note": ""}
    if text is None:
        label["failure_mode"] = ""
    return mcap_ros2_bag(tmp_path / "labelled", [
        (JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState",
         msg_definition("sensor_msgs/msg/JointState"), 1, state),
        (DEMO_INFO_TOPIC, "lff_msgs/msg/DemoInfo", msg_definition("lff_msgs/msg/DemoInfo", text),
         2, label)], hashes)


def test_a_label_of_another_lff_msgs_version_is_refused(tmp_path, mcap_ros2_bag, msg_definition):
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    current = msg_definition("lff_msgs/msg/DemoInfo").split("=" * 80)[0]  # DemoInfo.msg alone
    older = "\n".join(line for line in current.splitlines()
                      if not line.startswith("string failure_mode"))
    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(get_types_from_msg(older, "lff_msgs/msg/DemoInfo"))
    bag = label_bag(tmp_path, mcap_ros2_bag, msg_definition, older,
                    {"lff_msgs/msg/DemoInfo": store.hash_rihs01("lff_msgs/msg/DemoInfo")})
    with pytest.raises(BagError, match="the bag's lff_msgs/msg/DemoInfo definition differs from "
                                       "this build's"):
        read_demo_bag(bag)


def test_a_type_hash_that_does_not_match_the_definition_is_refused(tmp_path, mcap_ros2_bag,
                                                                   msg_definition):
    bag = label_bag(tmp_path, mcap_ros2_bag, msg_definition,
                    hashes={"lff_msgs/msg/DemoInfo": "RIHS01_" + "0" * 64})
    with pytest.raises(BagError, match="does not match its type hash"):
        read_demo_bag(bag)


@pytest.mark.parametrize("edit, reason", [
    (lambda text: text.replace("version: 9", "version: 10"), "rosbag2 version 10 is newer"),
    (lambda text: text.replace("storage_identifier: mcap", "storage_identifier: sqlite3"),
     "storage is 'sqlite3', expected 'mcap'"),
])
def test_metadata_this_reader_cannot_follow_is_refused(tmp_path, joint_states, info, edit,
                                                       reason):
    bag = good_bag(tmp_path, joint_states, info)
    metadata = bag / "metadata.yaml"
    metadata.write_text(edit(metadata.read_text()))
    with pytest.raises(BagError, match=reason):
        read_demo_bag(bag)


def test_damaged_files_give_bag_errors_and_nothing_else(tmp_path, joint_states, info):
    """Flipped bytes, overwritten blocks and cuts anywhere in the MCAP file or metadata.yaml:
    the read either succeeds (the damage hit message values) or raises BagError."""
    bag = good_bag(tmp_path, joint_states, info)
    originals = {name: (bag / name).read_bytes() for name in ("demo.mcap", "metadata.yaml")}
    rng = np.random.default_rng(2024)
    failures = 0
    for trial in range(48):
        name = "metadata.yaml" if trial % 4 == 3 else "demo.mcap"
        data = bytearray(originals[name])
        if trial % 3 == 0:
            for spot, value in zip(rng.integers(0, len(data), 8), rng.integers(0, 256, 8)):
                data[spot] = value
        elif trial % 3 == 1:
            data = data[:rng.integers(0, len(data))]
        else:
            start = int(rng.integers(0, len(data) - 64))
            data[start:start + 64] = rng.integers(0, 256, 64).astype(np.uint8).tobytes()
        (bag / name).write_bytes(bytes(data))
        try:
            read_demo_bag(bag)
        except BagError as exc:
            failures += 1
            assert str(exc).startswith(f"{bag}: ")
        (bag / name).write_bytes(originals[name])
    assert failures > 24


def test_a_failed_close_keeps_what_was_recorded_and_says_where(tmp_path, monkeypatch):
    bag = BagRecorder(tmp_path / "trial")
    bag.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState")
    for k in range(20):
        bag.write_message(JOINT_STATES_TOPIC, k + 1, joint_state_message(["a"], [0.1 * k]))

    real_rename, calls = os.rename, []

    def full_disk_once(*args):  # the move into place fails, the move aside does not
        calls.append(args)
        if len(calls) == 1:
            raise OSError(28, "No space left on device")
        return real_rename(*args)
    monkeypatch.setattr(os, "rename", full_disk_once)
    with pytest.raises(BagError, match="what was recorded is kept in .*trial.incomplete"):
        bag.close()
    monkeypatch.undo()
    kept = tmp_path / "trial.incomplete"
    assert not (tmp_path / "trial").exists()
    # the samples are there: the inner bag was finished before the rename failed
    assert len(read_demo_bag(kept / "trial").joint_states) == 20
    # and nothing blocks the next recording of the same name
    with BagRecorder(tmp_path / "trial") as again:
        again.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState")
        again.write_message(JOINT_STATES_TOPIC, 1, joint_state_message(["a"], [0.0]))
    assert (tmp_path / "trial" / "metadata.yaml").is_file()


def test_replacing_a_bag_switches_in_one_rename_of_its_metadata(tmp_path, joint_states, info,
                                                                monkeypatch):
    bag = good_bag(tmp_path, joint_states, info)
    replacement = JointStates(names=list(info.joints), stamps=[0.0], positions=[[1.0, 2.0]])
    renames = []
    real_replace = os.replace
    monkeypatch.setattr(os, "replace", lambda a, b: (renames.append(b), real_replace(a, b)))
    write_demo_bag(bag, replacement, info, overwrite=True)
    # the only rename into the bag is of its metadata: before it the old bag, after it the new
    assert [p for p in renames if Path(p).parent == bag] == [bag / "metadata.yaml"]
    np.testing.assert_array_equal(read_demo_bag(bag).joint_states.positions, [[1.0, 2.0]])
    assert len(list(bag.glob("*.mcap"))) == 1  # the old storage file is gone
