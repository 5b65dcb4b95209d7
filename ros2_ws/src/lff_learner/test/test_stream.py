"""One trial's stream (ROS-free): the end rule in the states' time, skipped and re-published
states, and the summary the learner node publishes."""
import numpy as np
import pytest

from lff_learner.envelope import Envelope, Limits
from lff_learner.policy import PolicyInfo
from lff_learner.stream import TrialEndDetector, TrialEndRule, TrialStream

JOINTS = ("a", "b")


def test_stream_stops_only_after_moving_and_staying_slow():
    detector = TrialEndDetector(TrialEndRule(max_duration=2.0, min_speed=0.05, settle_time=0.2))
    # a start from rest is not the end
    assert all(detector.update(2_000_000 * i, 0.01) is None for i in range(100))
    assert detector.update(200_000_000, 0.5) is None
    # an instant of slowness (the hand meeting an object) is not the end either
    assert detector.update(210_000_000, 0.0) is None
    assert detector.update(250_000_000, 0.5) is None
    assert detector.update(300_000_000, 0.01) is None
    assert detector.update(450_000_000, 0.01) is None
    assert "stayed below 0.05 rad/s for 0.2 s" in detector.update(500_000_000, 0.01)


def test_stream_stops_at_one_and_a_half_times_the_longest_demonstration():
    detector = TrialEndDetector(TrialEndRule(max_duration=1.0))
    assert detector.update(10_000_000_000, 1.0) is None       # times count from the first command
    assert detector.update(10_999_000_000, 1.0) is None
    assert "1.00 s passed" in detector.update(11_000_000_000, 1.0)


class ConstantPolicy:
    """A policy answering every state with one velocity."""

    def __init__(self, velocity):
        self.v = np.asarray(velocity, dtype=float)
        self.states = []

    def velocity(self, state, previous=None):
        self.states.append(np.array(state))
        return self.v.copy(), PolicyInfo(self.v, 0.5, 3)


def test_stream_maps_joints_by_name_and_computes_each_stamp_once():
    policy = ConstantPolicy([0.2, -0.1])
    stream = TrialStream(policy, JOINTS)
    # the state's joints come in another order and with an extra joint
    v = stream.command(["c", "b", "a"], [9.0, 2.0, 1.0], 2_000_000)
    assert np.allclose(v, [0.2, -0.1]) and np.allclose(policy.states[-1], [1.0, 2.0])
    # published again (a lockstep sim that did not hear the command): the same command again
    again = stream.command(["c", "b", "a"], [9.0, 2.0, 1.0], 2_000_000)
    assert again is v and len(policy.states) == 1
    assert stream.command(["c", "b", "a"], [9.0, 2.5, 1.5], 4_000_000) is not None
    summary = stream.stop("stopped")
    assert (summary.commands, summary.skipped_states, summary.stop_reason) == (2, 0, "stopped")
    assert summary.resent_commands == 1
    assert summary.duration == 0.002 and summary.mean_iterations == 3
    assert np.isclose(summary.peak_speed, np.hypot(0.2, 0.1))


def test_stream_skips_states_without_a_joint_or_finite_positions_and_says_why():
    said = []
    stream = TrialStream(ConstantPolicy([0.1, 0.1]), JOINTS, on_skip=lambda d: said.append(d()))
    assert stream.command(["a"], [1.0], 2_000_000) is None
    assert stream.command(["a", "b"], [1.0, float("nan")], 4_000_000) is None
    assert stream.command(["a", "b"], [1.0], 6_000_000) is None
    assert stream.skipped == 3
    assert "without b" in said[0] and "non-finite" in said[1] and "a position per name" in said[2]


def test_the_end_rule_ends_the_stream_at_the_same_step_whatever_the_clock_offset():
    ends = []
    for offset in (0, 123_456_000_000):
        stream = TrialStream(ConstantPolicy([1.0, 0.0]), JOINTS, TrialEndRule(max_duration=0.1))
        step = 0
        while stream.command(JOINTS, [0.0, 0.0], offset + step * 2_000_000) is not None \
                and stream.ended is None:
            step += 1
        ends.append((step, stream.ended))
    assert ends[0] == ends[1] and ends[0][0] == 50 and "0.10 s passed" in ends[0][1]


def test_a_clock_going_back_ends_the_stream():
    stream = TrialStream(ConstantPolicy([0.1, 0.1]), JOINTS)
    assert stream.command(JOINTS, [0.0, 0.0], 10_000_000) is not None
    assert stream.command(JOINTS, [0.0, 0.0], 2_000_000) is None
    assert "clock went back" in stream.ended
    assert stream.command(JOINTS, [0.0, 0.0], 12_000_000) is None  # and stays ended


def envelope(velocity=(1.0, 2.0)):
    limits = Limits("robot", JOINTS, np.array([-3.0, -3.0]), np.array([3.0, 3.0]),
                    np.array(velocity))
    return Envelope(JOINTS, np.array([[0.0, 1.0], [-0.5, 0.5]]), limits, margin_fraction=0.5)


def test_commands_never_exceed_the_velocity_limits_and_keep_their_direction():
    stream = TrialStream(ConstantPolicy([3.0, 2.0]), JOINTS, envelope=envelope())
    v = stream.command(JOINTS, [0.5, 0.0], 2_000_000)
    np.testing.assert_allclose(v, [1.0, 2.0 / 3.0])  # 3 rad/s against a 1 rad/s limit
    summary = stream.stop("done")
    assert summary.peak_limit_fraction == 3.0 and summary.bounded_commands == 1


@pytest.mark.parametrize("position", [[1.6, 0.0], [0.5, -1.01], [1e200, 0.0], [-1e308, 0.0]])
def test_a_state_far_from_the_demonstrations_ends_the_trial_before_the_policy_sees_it(position):
    policy = ConstantPolicy([0.1, 0.1])
    stream = TrialStream(policy, JOINTS, envelope=envelope())
    assert stream.command(JOINTS, [0.5, 0.0], 2_000_000) is not None
    assert stream.command(JOINTS, position, 4_000_000) is None
    assert stream.ended.startswith("left_region: ") and len(policy.states) == 1
    assert stream.summary.max_excursion > 0.0


def test_a_non_finite_velocity_ends_the_trial():
    stream = TrialStream(ConstantPolicy([np.nan, 0.0]), JOINTS, envelope=envelope())
    assert stream.command(JOINTS, [0.5, 0.0], 2_000_000) is None
    assert "non-finite velocity" in stream.ended


def test_the_margin_is_a_fraction_of_the_demonstrated_range_and_the_joint_limits_bound_it():
    e = envelope()
    np.testing.assert_allclose(e.low, [-0.5, -1.0])
    np.testing.assert_allclose(e.high, [1.5, 1.0])
    narrow = Envelope(JOINTS, np.array([[0.0, 0.0], [2.9, 2.95]]), e.limits, 0.5)
    np.testing.assert_allclose(narrow.low, [-0.05, 2.85])   # at least 0.05 rad
    np.testing.assert_allclose(narrow.high, [0.05, 3.0])    # never past the joint limit
