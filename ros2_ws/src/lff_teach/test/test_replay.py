"""Replaying a recorded 1-D trajectory on the simulated robot: the commands follow the samples,
and a throw replayed from its 30 fps samples gets the verdict of the scripted throw it samples."""
import numpy as np
import pytest

from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.task import get_task
from lff_sim_bridge.tasks.scripted import play
from lff_teach.replay import replay, trajectory_commands

DT = 0.002


def test_the_commands_integrate_to_the_interpolated_samples():
    stamps = np.array([0.0, 0.033, 0.07, 0.1, 0.1337])
    positions = np.array([-2.0, -1.9, -1.6, -1.45, -1.3])
    commands = trajectory_commands(stamps, positions, DT)
    assert commands.size == 67  # ceil(0.1337 / 0.002)
    reached = positions[0] + np.concatenate([[0.0], np.cumsum(commands) * DT])
    grid = np.minimum(np.arange(68) * DT, stamps[-1])
    # the last period is cut at the final sample: its mean velocity over the shorter span
    np.testing.assert_allclose(reached[:-1], np.interp(grid[:-1], stamps, positions),
                               atol=1e-12)
    assert commands[10] == pytest.approx((-1.9 + 2.0) / 0.033)   # a constant segment
    assert commands[-1] * DT == pytest.approx(-1.3 - np.interp(0.132, stamps, positions))


def test_bad_trajectories_are_refused():
    with pytest.raises(ValueError, match="one length"):
        trajectory_commands(np.array([0.0]), np.array([1.0]), DT)
    with pytest.raises(ValueError, match="increase"):
        trajectory_commands(np.array([0.0, 0.0]), np.array([1.0, 2.0]), DT)
    with pytest.raises(ValueError, match="positions"):
        trajectory_commands(np.array([0.0, 1.0]), np.array([1.0, np.nan]), DT)
    with pytest.raises(ValueError, match="1-D task"):
        replay(Simulation("nao"), np.array([0.0, 1.0]), np.array([-2.0, -1.3]))


@pytest.mark.parametrize("kind", ["short", "success", "long"])
def test_a_throw_replayed_from_30_fps_samples_gets_the_scripted_throws_verdict(kind):
    task = get_task("nao_basket")
    sim = Simulation(task.robot, task)
    attempt = task.reference_attempt(kind)
    expected = play(sim, attempt)
    # the scripted minimum-jerk throw, sampled at 30 fps (with its end) as a refined throw is
    t = np.append(np.arange(0.0, attempt.duration, 1 / 30), attempt.duration)
    s = t / attempt.duration
    q0, q1 = task.start_position, attempt.end_position
    positions = q0 + (q1 - q0) * (10 * s**3 - 15 * s**4 + 6 * s**5)
    outcome = replay(sim, t, positions)
    assert outcome.success == expected.success
    assert outcome.failure_mode == expected.failure_mode
