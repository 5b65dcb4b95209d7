"""Shared demonstration data for the bag store's tests, and a second bag writer
(mcap-ros2-support) independent of rosbags."""
import json
from pathlib import Path

import numpy as np
import pytest
from ament_index_python.packages import get_package_share_directory
from ruamel.yaml import YAML

from lff_common.bags import (DemoInfoData, JointStates, SkeletonFrame, TrialOutcomeData,
                             float64_multi_array_message, trial_outcome_message)

JOINTS = ["wam/base_yaw_joint", "wam/shoulder_pitch_joint", "wam/wrist_pitch_joint"]
EPOCH = 1_700_000_000.0  # wall-clock stamps: large values exercise the ns conversion


@pytest.fixture
def joint_states():
    """200 samples at 500 Hz of three joints with velocities and efforts."""
    rng = np.random.default_rng(11)
    t = EPOCH + np.arange(200) * 0.002
    return JointStates(names=list(JOINTS), stamps=t, positions=rng.normal(size=(200, 3)),
                       velocities=rng.normal(size=(200, 3)), efforts=rng.normal(size=(200, 3)))


@pytest.fixture
def info():
    return DemoInfoData(task="flipup", robot="wam", joints=(JOINTS[2], JOINTS[0]),
                        labelled=True, success=False, failure_mode="too_much", reward=0.25,
                        demonstrator="scripted-2", kind="kinesthetic", note="over the top",
                        stamp=EPOCH + 0.5)


@pytest.fixture
def skeleton_frames():
    """An arm swinging for 1 s at 30 fps on wall-clock stamps, its frame 10 holding a NaN (a
    lost joint) and its frame 20 nobody tracked."""
    names = ("neck", "right_shoulder", "right_elbow", "right_hand")
    rng = np.random.default_rng(5)
    frames = []
    for k in range(30):
        angle = 0.1 * k
        positions = np.array([[0.0, 0.5, 2.5], [0.2, 0.5, 2.5],
                              [0.2, 0.5 - 0.3 * np.cos(angle), 2.5 - 0.3 * np.sin(angle)],
                              [0.2, 0.5 - 0.55 * np.cos(angle), 2.5 - 0.55 * np.sin(angle)]])
        positions += rng.normal(scale=0.005, size=positions.shape)
        confidence = rng.uniform(0.6, 1.0, size=4)
        if k == 10:
            positions[1] = np.nan
        if k == 20:
            frames.append(SkeletonFrame(EPOCH + k / 30.0, (), np.zeros((0, 3)), np.zeros(0),
                                        frame_id="kinect"))
            continue
        frames.append(SkeletonFrame(EPOCH + k / 30.0, names, positions, confidence,
                                    frame_id="kinect"))
    return frames


@pytest.fixture
def extra():
    """A velocity command stream and a trial outcome, as a trial bag holds them."""
    commands = [(int((EPOCH + 0.01 * k) * 1e9), float64_multi_array_message([0.1 * k, -k]))
                for k in range(20)]
    outcome = TrialOutcomeData(trial_id=3, task="flipup", robot="wam", success=False,
                               label_source="human", reward=float("nan"), grade=-1,
                               duration=2.75, bag_path="sessions/s/trial_0003", note="fell",
                               failure_mode="too_little", stamp=EPOCH + 0.3)
    return {"/velocity_controller/commands": commands,
            "/lff/trial_outcome": [(int((EPOCH + 0.3) * 1e9), trial_outcome_message(outcome))]}


def _share(msgtype, suffix):
    package, _, base = msgtype.split("/")
    return Path(get_package_share_directory(package)) / "msg" / f"{base}.{suffix}"


@pytest.fixture
def msg_definition():
    """The ros2msg schema text of a type with a header, from the installed .msg files."""
    def build(msgtype, text=None):
        parts = [text if text is not None else _share(msgtype, "msg").read_text()]
        for dependency in ("std_msgs/msg/Header", "builtin_interfaces/msg/Time"):
            package, _, base = dependency.split("/")
            parts.append("=" * 80 + f"\nMSG: {package}/{base}\n"
                         + _share(dependency, "msg").read_text())
        return "\n".join(parts)
    return build


@pytest.fixture
def type_hash():
    """The RIHS01 hash rosidl generated for a type at build time."""
    def lookup(msgtype):
        return json.loads(_share(msgtype, "json").read_text())["type_hashes"][0]["hash_string"]
    return lookup


@pytest.fixture
def mcap_ros2_bag(type_hash):
    """Write a rosbag2 directory with mcap_ros2's writer and a hand-written metadata.yaml.

    ``messages``: (topic, msgtype, ros2msg definition, log time [ns], message as a dict);
    ``hashes``: msgtype -> type hash for metadata.yaml (default: rosidl's).
    """
    from mcap_ros2.writer import Writer

    def write(path, messages, hashes=None):
        path.mkdir()
        schemas, counts, types = {}, {}, {}
        with (path / f"{path.name}_0.mcap").open("wb") as stream:
            writer = Writer(stream)
            for topic, msgtype, definition, log_time, message in messages:
                if msgtype not in schemas:
                    schemas[msgtype] = writer.register_msgdef(msgtype, definition)
                writer.write_message(topic, schemas[msgtype], message, log_time=log_time)
                counts[topic] = counts.get(topic, 0) + 1
                types[topic] = msgtype
            writer.finish()
        times = [m[3] for m in messages]
        topics = [{"topic_metadata": {
            "name": topic, "type": types[topic], "serialization_format": "cdr",
            "offered_qos_profiles": [],
            "type_description_hash": (hashes or {}).get(types[topic]) or type_hash(types[topic])},
            "message_count": counts[topic]} for topic in counts]
        metadata = {"rosbag2_bagfile_information": {
            "version": 9, "storage_identifier": "mcap",
            "relative_file_paths": [f"{path.name}_0.mcap"],
            "duration": {"nanoseconds": max(times) - min(times)},
            "starting_time": {"nanoseconds_since_epoch": min(times)},
            "message_count": len(messages), "topics_with_message_count": topics,
            "compression_format": "", "compression_mode": "", "files": [], "custom_data": {},
            "ros_distro": "jazzy"}}
        with (path / "metadata.yaml").open("w") as stream:
            YAML(typ="safe").dump(metadata, stream)
        return path
    return write
