"""Demonstrations a roboticist already has: plain rosbag2 bags of /joint_states (no
/lff/demo_info), labelled by `ros2 run lff_teach label_bag` or by the FitModel request, and
fitted by the learner over DDS; a task name need not be one of the shipped tasks."""
import subprocess

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from lff_common.bags import JOINT_STATES_TOPIC, BagRecorder, joint_state_message, read_demo_bag
from lff_msgs.srv import FitModel

JOINTS = ["wam/base_yaw_joint", "wam/shoulder_pitch_joint"]


def plain_bag(path, amplitude, duration):
    """What `ros2 bag record /joint_states` leaves on a WAM: states of every joint, no label."""
    t = np.arange(0.0, duration + 0.4, 0.002)
    s = np.clip((t - 0.2) / duration, 0.0, 1.0)
    q = 1.66 - amplitude * (10 * s**3 - 15 * s**4 + 6 * s**5)
    with BagRecorder(path) as bag:
        bag.add_topic(JOINT_STATES_TOPIC, "sensor_msgs/msg/JointState")
        for k, (stamp, x) in enumerate(zip(t, q)):
            bag.write_message(JOINT_STATES_TOPIC, int(stamp * 1e9) + 1, joint_state_message(
                JOINTS, [0.0, float(x)], stamp=float(stamp)))
    return path


@pytest.fixture
def plain_bags(tmp_path):
    return [plain_bag(tmp_path / "slow", 0.46, 1.6), plain_bag(tmp_path / "fast", 0.47, 0.6)]


def label_bag(*args):
    return subprocess.run(["ros2", "run", "lff_teach", "label_bag", *map(str, args)],
                          capture_output=True, text=True, timeout=60)


def test_label_bag_adds_a_label_another_reader_reads(plain_bags):
    bag = plain_bags[0]
    assert read_demo_bag(bag).info is None
    done = label_bag(bag, "--failure-mode", "too_little", "--task", "pour_coffee",
                     "--robot", "wam", "--joints", JOINTS[1])
    assert done.returncode == 0, done.stderr
    info = read_demo_bag(bag).info
    assert (info.task, info.robot, info.joints, info.failure_mode, info.success) == \
        ("pour_coffee", "wam", (JOINTS[1],), "too_little", False)
    (mcap,) = bag.glob("*.mcap")
    with mcap.open("rb") as stream:
        topics = {channel.topic for _, channel, _, _ in make_reader(
            stream, decoder_factories=[DecoderFactory()]).iter_decoded_messages()}
    assert topics == {JOINT_STATES_TOPIC, "/lff/demo_info"}
    relabel = label_bag(bag, "--success", "--reward", "1.0")
    assert relabel.returncode == 0 and read_demo_bag(bag).info.task == "pour_coffee"
    bad = label_bag(bag, "--failure-mode", "x", "--joints", "no_such_joint")
    assert bad.returncode == 2 and "no_such_joint" in bad.stderr


def test_the_learner_fits_plain_bags_with_labels_from_the_request(ros, launch, tmp_path,
                                                                 plain_bags):
    launch.run("lff_learner", "learner", wait_node="learner",
               params={"model_dir": str(tmp_path / "m"), "robot": "wam", "k_max": 3,
                       "restarts": 2})
    fit = ros.client(FitModel, "/learner/fit")
    bags = [str(b) for b in plain_bags]
    # no label anywhere: failures of unknown mode, enough for dmm and mean
    unknown = ros.call(fit, FitModel.Request(bag_paths=bags, method="dmm",
                                             joints=[JOINTS[1]]))
    assert unknown.ok, unknown.message
    balanced = ros.call(fit, FitModel.Request(bag_paths=bags, method="balanced",
                                              joints=[JOINTS[1]]))
    assert not balanced.ok and "balanced needs a failure_mode on every demonstration" in \
        balanced.message
    assert balanced.result == FitModel.Response.RESULT_REFUSED
    labelled = ros.call(fit, FitModel.Request(bag_paths=bags, method="balanced",
                                              joints=[JOINTS[1]],
                                              failure_modes=["too_little", "too_much"]))
    assert labelled.ok, labelled.message
    assert labelled.status.method == "balanced"
    wrong_count = ros.call(fit, FitModel.Request(bag_paths=bags, method="balanced",
                                                 failure_modes=["too_little"]))
    assert not wrong_count.ok and "one label per bag" in wrong_count.message


def test_without_a_robot_the_fit_says_how_to_give_the_limits(ros, launch, tmp_path, plain_bags):
    launch.run("lff_learner", "learner", wait_node="learner",
               params={"model_dir": str(tmp_path / "m"), "k_max": 2, "restarts": 1})
    fit = ros.client(FitModel, "/learner/fit")
    reply = ros.call(fit, FitModel.Request(bag_paths=[str(b) for b in plain_bags],
                                           joints=[JOINTS[1]]))
    assert not reply.ok and "set the robot parameter" in reply.message
    assert "velocity_limits" in reply.message
