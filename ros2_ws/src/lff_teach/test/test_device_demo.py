"""Teaching-device demonstrations ([HDM20] Sect. IV-A): the scripted person's plan, a success
recorded at 5 Hz into a device bag labelled with the monitor's verdict, the teach session's
device mode bounding a take by stamps and refusing what it cannot record."""
import numpy as np
import pytest

from lff_common.bags import POSE_STAMPED_TYPE, pose_stamped_message, read_pose_bag
from lff_common.bags.typestore import typestore
from lff_teach.config import TEACH
from lff_teach.device_demo import DeviceDemonstration, record_device_demonstration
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


def device_pose(stamp_ns: int) -> bytes:
    message = pose_stamped_message(np.array([0.5, 0.1, 0.2]), np.array([1.0, 0.0, 0.0, 0.0]),
                                   stamp=stamp_ns / 1e9)
    return bytes(typestore().serialize_cdr(message, POSE_STAMPED_TYPE))


@pytest.mark.parametrize("lost, whole", [(None, True), (37, False)])
def test_a_device_take_is_bounded_by_stamps_and_checked_whole(tmp_path, lost, whole):
    """A take from the sim's reset stamp to its last pose, as device_teleop asks for: a pose of
    the trial before and the start pose published again are left out, every 20th of the 100 Hz
    poses is kept, and a pose lost in between (kept or not) makes the take incomplete."""
    session = TeachSession(TEACH.config({"mode": "device", "output_dir": str(tmp_path),
                                         "task": "peg_in_hole"}))
    period, first = 10_000_000, 5_000_000_000
    assert session.start(from_stamp_ns=first).ok
    assert not session.on_pose(device_pose(first - period), first - period)
    for k in [0, 0, *range(1, 101)]:
        if k != lost:
            session.on_pose(device_pose(first + k * period), first + k * period)
    last = first + 100 * period
    assert session.recorded(last) and not session.recorded(last + period)
    reply = session.stop(last, until_ns=last)
    assert reply.ok == whole and reply.samples == 6, reply.message
    assert whole or "lost 1 pose(s)" in reply.message
    bag = read_pose_bag(reply.bag_path)
    np.testing.assert_allclose(bag.stamps - first / 1e9, np.arange(6) * 0.2, atol=1e-9)


def test_the_shared_demonstration_counts_what_a_take_keeps():
    demo = DeviceDemonstration("overshoot_-x", 4)
    assert demo.periods == 1000 and demo.stamp_ns(1000) == 10_000_000_000
    assert demo.samples(5.0) == 51 and demo.samples(100.0) == 1001
    assert demo.times[0] == 0.0 and abs(demo.times[-1] - 10.0) < 1e-9


def test_device_mode_without_poses_keeps_nothing(tmp_path):
    session = TeachSession(TEACH.config({"mode": "device", "output_dir": str(tmp_path),
                                         "task": "peg_in_hole"}))
    assert session.start().ok
    assert not session.on_pose(b"\x00\x01", 1)                  # too short: the take fails
    reply = session.stop(10)
    assert not reply.ok and not any(tmp_path.iterdir())
