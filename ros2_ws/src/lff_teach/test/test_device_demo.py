"""Teaching-device demonstrations ([HDM20] Sect. IV-A): the scripted person's plan, a success
recorded at 5 Hz into a device bag labelled with the monitor's verdict, the teach session's
device mode refusing what it cannot record."""
import numpy as np
import pytest

from lff_common.bags import read_pose_bag
from lff_teach.config import TEACH
from lff_teach.device_demo import record_device_demonstration
from lff_teach.device_person import DEVICE_KINDS, plan
from lff_teach.teach_session import TeachSession


def test_plans_share_the_approach_and_end_where_their_kind_says():
    hole, start = (0.5, 0.11, 0.13), (0.5, 0.08, 0.15)
    ends = {k: plan(k, hole, start, np.random.default_rng(1))[-1].tip for k in DEVICE_KINDS}
    assert ends["success"][2] < hole[2] - 0.018                 # down to the bottom
    assert ends["overshoot_+x"][0] > hole[0] + 0.01 and ends["overshoot_-x"][0] < hole[0] - 0.01
    assert ends["overshoot_+y"][1] > hole[1] + 0.01 and ends["overshoot_-y"][1] < hole[1] - 0.01
    with pytest.raises(ValueError, match="kind"):
        plan("sideways", hole, start, np.random.default_rng(0))


def test_a_successful_demonstration_is_recorded_at_5_hz_and_labelled(tmp_path):
    reply, outcome = record_device_demonstration("success", 2, tmp_path)
    assert reply.ok and outcome.success
    bag = read_pose_bag(reply.bag_path)
    assert len(bag.stamps) == 51 and np.allclose(np.diff(bag.stamps), 0.2)
    assert bag.info.labelled and bag.info.success and bag.info.kind == "device"
    assert bag.info.robot == "ur5" and bag.info.task == "peg_in_hole"
    assert bag.positions[-1, 2] < 0.113                         # the tip at the bottom


def test_device_mode_without_poses_keeps_nothing(tmp_path):
    session = TeachSession(TEACH.config({"mode": "device", "output_dir": str(tmp_path),
                                         "task": "peg_in_hole"}))
    assert session.start().ok
    assert not session.on_pose(b"\x00\x01", 1)                  # too short: the take fails
    reply = session.stop(10)
    assert not reply.ok and not any(tmp_path.iterdir())
