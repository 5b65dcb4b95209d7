"""Trajectory generation (math.md §5) with stand-in policies whose trajectories are known."""
import numpy as np
import pytest

from lff_learner.policy import PolicyInfo
from lff_learner.rollout import rollout


class FieldPolicy:
    """velocity = f(state); records what it was asked."""

    def __init__(self, field):
        self.field = field
        self.calls = []

    def velocity(self, state, previous=None):
        self.calls.append((np.array(state), None if previous is None else np.array(previous)))
        v = np.asarray(self.field(state), dtype=float)
        return v, PolicyInfo(v, 0.25, 3)


def test_constant_velocity_runs_to_the_time_limit():
    policy = FieldPolicy(lambda x: [1.0, -0.5])
    run = rollout(policy, [0.0, 1.0], 0.01, max_duration=0.5, min_speed=0.1)
    assert run.stop_reason == "max_duration"
    assert len(run.velocities) == 50 and len(run.positions) == 51
    np.testing.assert_allclose(run.positions[-1], [0.5, 0.75], rtol=1e-12)
    np.testing.assert_allclose(run.times[-1], 0.5)
    np.testing.assert_array_equal(run.iterations, 3)
    np.testing.assert_array_equal(run.exploration, 0.25)


def test_previous_answer_is_passed_back_as_the_warm_start():
    policy = FieldPolicy(lambda x: -x + 1.0)
    rollout(policy, [0.0], 0.1, max_duration=0.3, min_speed=0.0)
    assert policy.calls[0][1] is None
    np.testing.assert_allclose(policy.calls[1][1], [1.0])


def test_a_decaying_field_stops_at_low_speed_near_its_fixed_point():
    """x' = 2 - x: Euler steps approach 2; the speed drops below 0.01 at a known step."""
    dt = 0.01
    run = rollout(FieldPolicy(lambda x: 2.0 - x), [0.0], dt, max_duration=100.0, min_speed=0.01)
    assert run.stop_reason == "min_speed"
    expected_steps = int(np.ceil(np.log(0.01 / 2.0) / np.log(1 - dt)))
    assert len(run.velocities) == expected_steps
    assert run.positions[-1, 0] == pytest.approx(2.0, abs=0.011)


def test_joint_limits_clip_positions_and_stop_the_motion():
    run = rollout(FieldPolicy(lambda x: [1.0]), [0.0], 0.1, max_duration=10.0, min_speed=0.01,
                  joint_limits=[[-1.0, 0.45]])
    assert run.positions.max() == pytest.approx(0.45)
    assert run.stop_reason == "joint_limit"
    np.testing.assert_allclose(run.velocities[-1], [0.5])   # what was actually applied


def test_a_policy_at_rest_does_not_move():
    run = rollout(FieldPolicy(lambda x: [0.0]), [0.3], 0.01, max_duration=1.0, min_speed=1e-3)
    assert len(run.velocities) == 0 and run.stop_reason == "min_speed"
    np.testing.assert_array_equal(run.positions, [[0.3]])


@pytest.mark.parametrize("kwargs, message", [
    ({"x0": [np.nan]}, "NaN"),
    ({"dt": 0.0}, "dt"),
    ({"max_duration": -1.0}, "max_duration"),
    ({"min_speed": -0.1}, "min_speed"),
    ({"joint_limits": [[1.0, -1.0]]}, "lower < upper"),
    ({"joint_limits": [[0.5, 1.0]]}, "outside"),
    ({"joint_limits": [[0.0, 1.0], [0.0, 1.0]]}, "shape"),
])
def test_bad_arguments_are_refused(kwargs, message):
    args = {"x0": [0.0], "dt": 0.01, "max_duration": 1.0, "min_speed": 0.0, **kwargs}
    with pytest.raises(ValueError, match=message):
        rollout(FieldPolicy(lambda x: [1.0]), args.pop("x0"), args.pop("dt"), **args)
