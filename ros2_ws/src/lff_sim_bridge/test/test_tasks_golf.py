"""Mini-golf: the greens in the scene, the putter set down at the ball, the strike, the verdicts,
determinism, the checks on theta, and the platforms (golf and the abstract 4-D one)."""
import math

import mujoco
import numpy as np
import pytest

from lff_sim_bridge.parameter_task import ParameterSpace
from lff_sim_bridge.platforms import AbstractPlatform, get_platform, platform_names
from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.task import get_task
from lff_sim_bridge.tasks.golf import (BALL_RADIUS, FIXED_BALL, PENDULUM, REWARD_SCALE, SWING,
                                       backswing)
from lff_sim_bridge.tasks.greens import GREENS, GREEN_LEVEL, HOLE, fill_hfield, max_slope

HOLED = {"golf_wavy": [0.6462, -0.2295, 1.8137, 0.122], "golf_wavy_2d": [1.7151, -0.0226],
         "golf_arctan_2d": [2.2227, -0.0262]}
"""Shots that hole (measured; docs/tasks.md has the windows)."""


@pytest.fixture(scope="module")
def wavy():
    return get_platform("golf_wavy")


def test_the_scene_holds_each_greens_heights():
    sim = Simulation("putter", "golf_wavy")
    model = sim.model
    for green in GREENS.values():
        fill_hfield(model, green)
        field = model.hfield("green")
        rows, cols = int(field.nrow[0]), int(field.ncol[0])
        data = model.hfield_data[:rows * cols].reshape(rows, cols)
        geom_z = model.geom("green").pos[2]
        for i, j in ((0, 0), (100, 200), (57, 311), (200, 400)):
            x, y = 4.0 * j / (cols - 1), -1.0 + 2.0 * i / (rows - 1)
            height = geom_z + data[i, j] * field.size[2]
            assert height == pytest.approx(GREEN_LEVEL + green.height(x, y), abs=1e-6)


def test_greens_are_gentle_where_a_ball_is_placed_and_the_hole_is_a_pit():
    tee = (0.4, 1.2, -0.6, 0.6)
    assert max_slope(GREENS["wavy"]) < 0.065
    assert max_slope(GREENS["arctan"], tee) < 0.02
    assert 0.12 < max_slope(GREENS["arctan"]) < 0.14   # the tier's edge
    for green in GREENS.values():
        assert green.height(*HOLE) == pytest.approx(green.surface(*HOLE) - 0.1)


@pytest.mark.parametrize("task", ["golf_wavy", "golf_arctan"])
def test_the_putter_is_set_down_at_the_ball_and_a_ball_at_rest_stays_put(task):
    sim = Simulation("putter", task)
    theta = [1.2, -0.6, 2.0, 0.3]
    sim.reset(parameters=theta)
    ball = sim.data.body("ball")
    start = ball.xpos.copy()
    np.testing.assert_allclose(sim.model.body("putter/base_link").pos[:2], theta[:2])
    assert start[2] == pytest.approx(sim.task.green.world_height(1.2, -0.6) + BALL_RADIUS,
                                     abs=2e-3)
    aim, swing = sim.joint_state().position
    assert aim == pytest.approx(0.3) and swing == pytest.approx(-backswing(2.0))
    for _ in range(500):  # 1 s without a stroke
        sim.step([0.0, 0.0])
    assert np.linalg.norm(ball.xpos - start) < 5e-3


def test_the_head_strikes_the_ball_at_about_its_own_speed(wavy):
    launch = []
    for speed in (1.0, 1.8, 2.6):
        sim = wavy.sim
        sim.reset(parameters=[0.8, 0.0, speed, 0.0])
        fastest = 0.0
        for step in range(400):   # the stroke and the first 0.2 s of the roll
            sim.step(wavy.task.command(step, sim.control_period))
            fastest = max(fastest, float(np.linalg.norm(sim.data.body("ball").cvel[3:])))
        launch.append(fastest / speed)
    assert all(1.0 <= r <= 1.25 for r in launch), launch


def test_a_stroke_peaks_at_the_bottom_with_the_commanded_head_speed():
    task = get_task("golf_wavy")
    task.set_parameters([0.8, 0.0, 2.0, 0.0])
    commands = np.array([task.command(k, 0.002)[1] for k in range(400)])
    assert commands.max() * PENDULUM == pytest.approx(2.0, rel=1e-3)
    assert commands.sum() * 0.002 == pytest.approx(2 * backswing(2.0))
    assert np.all(commands[300:] == 0.0)   # the 0.6 s stroke is over


@pytest.mark.parametrize("task, theta, mode", [
    ("golf_wavy", HOLED["golf_wavy"], ""),
    ("golf_wavy_2d", HOLED["golf_wavy_2d"], ""),
    ("golf_arctan_2d", HOLED["golf_arctan_2d"], ""),
    ("golf_arctan_2d", [1.5, 0.0], "short"),
    ("golf_wavy_2d", [0.8, 0.0], "short"),
    ("golf_wavy_2d", [3.0, -0.5], "off_green"),
])
def test_verdicts(task, theta, mode):
    attempt = get_platform(task).attempt(theta)
    outcome, shot = attempt.outcome, attempt.observation
    assert outcome.failure_mode == mode and outcome.success == (mode == ""), outcome
    if outcome.success:
        assert shot.holed and outcome.reward == 1.0
        assert math.hypot(*(shot.end - HOLE)) < 0.054
    else:
        assert outcome.reward == pytest.approx(
            math.exp(-float(np.linalg.norm(shot.end - HOLE)) / REWARD_SCALE))
        assert shot.off_green == (mode == "off_green")
    if task.endswith("_2d"):
        np.testing.assert_allclose(shot.start, FIXED_BALL)


def test_the_same_theta_gives_the_same_trial(wavy):
    first = wavy.attempt([1.0, 0.2, 1.7, -0.1], record=True)
    wavy.attempt(HOLED["golf_wavy"])
    again = wavy.attempt([1.0, 0.2, 1.7, -0.1], record=True)
    assert first.outcome == again.outcome
    np.testing.assert_array_equal(first.robot.positions, again.robot.positions)
    assert first.robot.controlled == ("putter/aim_joint", SWING)
    assert first.robot.commands.shape == (first.robot.stamps.size - 1, 2)


@pytest.mark.parametrize("theta, message", [
    ([0.8, 0.0, 2.0], r"parameters: expected 4 values \(ball_x, ball_y, speed, angle\), got 3"),
    ([0.8, 0.0, 3.5, 0.0], r"parameters: speed = 3.5 m/s is outside its range \[0.5, 3\] m/s"),
    ([0.8, 0.0, 2.0, math.nan], r"angle = nan rad is outside"),
    ([2.0, 0.0, 2.0, 0.0], r"ball_x = 2 m is outside its range \[0.4, 1.2\] m"),
])
def test_a_bad_theta_is_refused_by_name_and_changes_nothing(wavy, theta, message):
    wavy.sim.reset(parameters=[1.0, 0.1, 1.5, 0.2])
    with pytest.raises(ValueError, match=message):
        wavy.sim.reset(parameters=theta)
    np.testing.assert_array_equal(wavy.task.parameters, [1.0, 0.1, 1.5, 0.2])


def test_parameters_for_a_task_without_them_are_refused():
    with pytest.raises(ValueError, match="parameters: the task flipup takes no parameters"):
        Simulation("wam", "flipup").reset(parameters=[1.0])


def test_the_abstract_platform_has_one_goal_and_graded_colours():
    platform = AbstractPlatform()
    goal = platform.goal
    assert platform.attempt(goal + 0.05 / 2).outcome.success
    near = platform.attempt(goal + [0.07, 0, 0, 0]).outcome
    assert not near.success and near.failure_mode == "miss" and near.reward == 0.9
    levels = [platform.attempt(goal + [d, 0, 0, 0]).outcome.reward for d in (0.1, 0.2, 0.3)]
    assert levels == sorted(levels, reverse=True) == [0.8, 0.7, 0.6]
    assert platform.attempt(np.zeros(4)).outcome.reward == 0.0
    with pytest.raises(ValueError, match=r"p2 = 1.5 is outside its range \[0, 1\]"):
        platform.attempt([0.5, 1.5, 0.5, 0.5])


def test_platforms_by_name():
    assert platform_names() == ("abstract_4d", "golf_arctan", "golf_arctan_2d", "golf_wavy",
                                "golf_wavy_2d")
    assert get_platform("golf_arctan_2d").space.names == ("speed", "angle")
    with pytest.raises(ValueError, match="unknown platform 'golf'"):
        get_platform("golf")


def test_a_parameter_space_checks_its_own_definition():
    with pytest.raises(ValueError, match="lower must be below upper, got b in"):
        ParameterSpace(("a", "b"), [0, 1], [1, 1], ("", ""))
    with pytest.raises(ValueError, match="one unit per parameter"):
        ParameterSpace(("a", "b"), [0, 0], [1, 1], ("",))


def test_the_hfield_size_is_checked():
    model = Simulation("putter", "golf_wavy").model
    model.hfield_size[0, 2] = 0.5
    with pytest.raises(ValueError, match="green: expected size 2 1 0.24"):
        fill_hfield(model, GREENS["wavy"])
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_HFIELD, "green") == 0
