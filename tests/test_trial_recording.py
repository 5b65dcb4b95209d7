"""The trial manager's recording of a trial's joint states (lff_learner.ros.session_io): a
trial's bag holds its own states only, and a recording that lost states is known before the
trial is labelled or merged (the runner then runs the trial again, TrialLost)."""
from __future__ import annotations

from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from lff_learner.config import TRIAL_MANAGER
from lff_learner.ros.session_io import SessionIo

PERIOD_NS = 2_000_000   # 500 Hz


class Recorder:
    def __init__(self):
        self.stamps = []

    def write(self, topic, stamp, data):
        self.stamps.append(stamp)


def state(stamp_ns):
    msg = JointState(name=["j"], position=[0.0])
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    return serialize_message(msg)


def test_a_trial_bag_holds_its_own_states_and_a_lost_state_is_found(ros):
    io = SessionIo(TRIAL_MANAGER.config(), lambda: False)
    try:
        recorder = Recorder()
        start = 100 * PERIOD_NS
        io.record(recorder, start)
        # a late state of the trial before, the start state twice (a waiting lockstep sim
        # publishes it again), then the trial
        for k in (98, 99, 100, 100, 101, 102, 103):
            io._on_state(state(k * PERIOD_NS))
        assert recorder.stamps == [k * PERIOD_NS for k in (100, 101, 102, 103)]
        assert io.recording_gap(103 * PERIOD_NS * 1e-9) == ""
        for k in (106, 107):  # 104 and 105 lost on the way
            io._on_state(state(k * PERIOD_NS))
        assert io.recording_gap(103 * PERIOD_NS * 1e-9) == ""   # before the verdict only
        gap = io.recording_gap(107 * PERIOD_NS * 1e-9)
        assert gap.startswith("the recording lost 2 joint state(s)"), gap
        assert gap.endswith("before the verdict"), gap
        io.record(None)
        io._on_state(state(108 * PERIOD_NS))
        assert recorder.stamps[-1] == 107 * PERIOD_NS
    finally:
        io.close()  # stop its executor's thread before the session's rclpy shutdown
        io.node.destroy_node()
