"""Scripted minimum-jerk attempts: the profile against its closed form, attempts, playing them."""
import math

import numpy as np
import pytest

from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.task import get_task, task_names
from lff_sim_bridge.tasks.scripted import (REFERENCE_FACTORS, Attempt, ScriptedTask,
                                           minimum_jerk, play, attempt_states)

DT = 0.002


def closed_form(q0, q1, duration, t):
    """Flash and Hogan's minimum-jerk position, typed from the formula."""
    s = np.clip(t / duration, 0.0, 1.0)
    return q0 + (q1 - q0) * (10 * s**3 - 15 * s**4 + 6 * s**5)


@pytest.mark.parametrize("q0, q1, duration", [(0.3, -0.5, 0.73), (1.75, 1.25, 0.6),
                                              (-2.0, -1.3, 0.161)])
def test_commands_integrate_onto_the_profile(q0, q1, duration):
    v = minimum_jerk(q0, q1, duration, DT)
    assert v.shape == (math.ceil(duration / DT),)
    t = np.arange(1, v.size + 1) * DT
    np.testing.assert_allclose(q0 + np.cumsum(v) * DT, closed_form(q0, q1, duration, t),
                               rtol=0, atol=1e-12)
    assert np.all(np.sign(v) == np.sign(q1 - q0))


def test_profile_is_a_bell_peaking_at_1_875_times_the_mean_velocity():
    q0, q1, duration = 0.0, 0.9, 0.8   # 400 periods: the peak falls between two of them
    v = minimum_jerk(q0, q1, duration, DT)
    peak = 1.875 * (q1 - q0) / duration
    # Each command is a period's mean velocity: the two around mid-time fall short of the peak
    # by the bell's curvature, |v''| DT^2 / 6 with v'' = -30 (q1 - q0) / T^3 there.
    assert peak - 5 * (q1 - q0) * DT**2 / duration**3 * 1.01 < v.max() < peak
    np.testing.assert_allclose(v, v[::-1], atol=1e-12)
    assert np.argmax(v) in (v.size // 2 - 1, v.size // 2)
    # The derivative of the closed form at mid-period, by central differences.
    mid = (np.arange(v.size) + 0.5) * DT
    h = 1e-6
    derivative = (closed_form(q0, q1, duration, mid + h)
                  - closed_form(q0, q1, duration, mid - h)) / (2 * h)
    np.testing.assert_allclose(v, derivative, atol=peak * 1e-5)


@pytest.mark.parametrize("args, message", [
    ((math.nan, 1.0, 0.5, DT), "q0 must be finite"),
    ((0.0, math.inf, 0.5, DT), "q1 must be finite"),
    ((0.0, 1.0, 0.0, DT), "duration must be > 0"),
    ((0.0, 1.0, 0.5, -DT), "dt must be > 0"),
])
def test_minimum_jerk_rejects_bad_arguments(args, message):
    with pytest.raises(ValueError, match=message):
        minimum_jerk(*args)


def test_attempt_with_a_peak_velocity():
    attempt = Attempt.with_peak(1.75, 1.25, 1.3)
    assert attempt.duration == pytest.approx(1.875 * 0.5 / 1.3)
    assert attempt.peak_velocity(1.75) == pytest.approx(1.3)
    v = minimum_jerk(1.75, attempt.end_position, attempt.duration, DT)
    assert np.abs(v).max() == pytest.approx(1.3, rel=1e-4)
    with pytest.raises(ValueError, match="peak_velocity must be > 0"):
        Attempt.with_peak(0.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="end: the attempt must move the joint"):
        Attempt.with_peak(1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="duration must be > 0"):
        Attempt(duration=-1.0, end_position=0.0)
    with pytest.raises(ValueError, match="end_position must be finite"):
        Attempt(duration=1.0, end_position=math.nan)


@pytest.mark.parametrize("name", ["flipup", "basket", "nao_basket"])
def test_each_task_names_its_attempts(name):
    assert name in task_names()
    task = get_task(name)
    assert isinstance(task, ScriptedTask) and len(task.controlled_joints) == 1
    slow, fast = task.failure_modes
    low, high = task.success_window
    centre = 0.5 * (low + high)
    assert set(task.attempt_peaks) == {slow, "success", fast}
    peaks = {kind: task.reference_attempt(kind).peak_velocity(task.start_position)
             for kind in task.attempt_peaks}
    assert peaks == pytest.approx({slow: REFERENCE_FACTORS[0] * centre, "success": centre,
                                   fast: REFERENCE_FACTORS[1] * centre})
    assert peaks[slow] < low < peaks["success"] < high < peaks[fast]
    assert all(task.reference_attempt(kind).end_position == task.end_position
               for kind in peaks)
    with pytest.raises(ValueError, match=f"kind: {name} has the attempts .*; got 'nope'"):
        task.reference_attempt("nope")


@pytest.mark.parametrize("name", ["flipup", "basket", "nao_basket"])
def test_the_mean_of_the_two_reference_failures_fails_too_slow(name):
    """Their midpoint (where Balanced Mean starts, [GB11]) and their harmonic mean (where a mean
    velocity over position lands when each failure counts by the time it spends there, as in
    one mixture fitted to both) both lie below the window: averaging them does not succeed."""
    task = get_task(name)
    sim = Simulation(task.robot, task)
    slow, fast = (task.attempt_peaks[kind] for kind in task.failure_modes)
    for peak in (0.5 * (slow + fast), 2.0 * slow * fast / (slow + fast)):
        assert peak < task.success_window[0]
        assert play(sim, task.attempt(peak)).failure_mode == task.failure_modes[0], peak


@pytest.mark.parametrize("name, limit_fraction", [("flipup", 0.72), ("basket", 0.72),
                                                   ("nao_basket", 0.7)])
def test_window_survives_small_timing_changes_and_is_well_inside_the_velocity_limit(
        name, limit_fraction):
    task = get_task(name)
    sim = Simulation(task.robot, task)
    centre = 0.5 * sum(task.success_window)
    for factor in (0.98, 1.02):
        assert play(sim, task.attempt(centre * factor)).success
    limit = sim.robot.velocity_limit[sim.robot.index(task.joint)]
    assert task.success_window[1] <= limit_fraction * limit


def test_attempt_states_step_until_the_verdict_and_play_returns_it():
    task = get_task("flipup")
    sim = Simulation("wam", task)
    attempt = task.reference_attempt("success")
    states = list(attempt_states(sim, attempt))
    outcome = sim.outcome()
    assert outcome is not None and states[-1].time == pytest.approx(outcome.time)
    assert len(states) == round(outcome.time / sim.control_period)
    # The joint follows the commanded profile and holds the end position.
    joint = sim.robot.index(task.joint)
    assert states[-1].position[joint] == pytest.approx(task.end_position, abs=2e-3)
    assert play(sim, attempt) == outcome   # deterministic


def test_attempt_states_need_a_one_joint_task():
    with pytest.raises(ValueError, match="expected a Simulation of a 1-D task"):
        next(attempt_states(Simulation("wam"), Attempt(duration=0.5, end_position=1.0)))
