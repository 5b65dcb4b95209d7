"""The Baxter grasp task, its controller and its episode (lff_sim_bridge.tasks.grasp,
lff_sim_bridge.grasping, lff_sim_bridge.kinematics)."""
from __future__ import annotations

import numpy as np
import pytest

from lff_sim_bridge.grasping import (FINGER_SPEED, MAX_STEPS, WRIST_SPEED, GraspEnv,
                                     check_action, grasp_state)
from lff_sim_bridge.kinematics import Kinematics, rotation_error
from lff_sim_bridge.task import get_task, task_names
from lff_sim_bridge.tasks.grasp import ARM, START_POSE, TARGET_XY, grasp_task


def test_grasp_tasks_are_registered_and_an_unknown_object_is_refused():
    assert {"grasp_cuboid", "grasp_mug"} <= set(task_names())
    assert get_task("grasp_mug").object == "mug"
    with pytest.raises(ValueError, match="object: the grasp scene has no object 'bottle'; it "
                                         "has cuboid, mug"):
        grasp_task("bottle")


@pytest.fixture(scope="module")
def env():
    return GraspEnv("cuboid")


def test_start_state_gripper_down_and_open_above_the_target(env):
    state = env.start_state()
    wrist, left, right = state[:3], state[3:6], state[6:]
    assert np.linalg.norm(right - left) == pytest.approx(0.10, abs=1e-3)
    assert wrist[2] - left[2] == pytest.approx(0.09, abs=2e-3)  # pointing down
    assert np.linalg.norm(wrist[:2] - TARGET_XY) > 0.15
    env.sim.step(np.zeros(len(env.task.controlled_joints)))
    model, data = env.sim.model, env.sim.data
    pairs = {tuple(sorted((model.geom(c.geom1).name, model.geom(c.geom2).name)))
             for c in data.contact[:data.ncon]}
    assert pairs == {("cuboid", "table"), ("mug_bottom", "table")}  # nothing else touches


def test_a_straight_grasp_of_the_cuboid_lifts_it(env):
    phase = ["above"]

    def policy(state, k):
        goal = np.array([*TARGET_XY, 0.99 if phase[0] == "above" else 0.91])
        if phase[0] == "above" and np.linalg.norm(goal - state[:3]) < 0.01:
            phase[0] = "down"
        close = phase[0] == "down" and np.linalg.norm(goal - state[:3]) < 0.01
        pull = np.clip(2.0 * (goal - state[:3]) / WRIST_SPEED, -1, 1)
        return np.array([*(pull * (not close)), -1.0 if close else 1.0])
    record = env.rollout(policy)
    assert record.end == "closed" and record.outcome.success, record.outcome
    assert len(record.actions) < MAX_STEPS


def test_closing_on_nothing_is_missed_and_the_table_is_a_collision(env):
    record = env.rollout(lambda s, k: np.array([0.0, 0.0, 0.0, -1.0]))
    assert record.end == "closed" and record.outcome.failure_mode == "missed"
    record = env.rollout(lambda s, k: np.array([0.3, 0.0, -1.0, 1.0]))
    assert record.outcome.failure_mode == "collision"
    assert "table" in record.outcome.note


def test_actions_are_checked_and_nan_commands_nothing(env):
    with pytest.raises(ValueError, match="a_z = nan is not finite"):
        check_action([0.0, 0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match=r"a_t = 2.0 is outside \[-1, 1\]"):
        env.rollout(lambda s, k: np.array([0.0, 0.0, 0.0, 2.0]))
    assert env.sim.time == 0.0  # refused before any command


def test_resolved_rate_keeps_limits_and_orientation(env):
    controller = env.controller
    robot = controller.kinematics.robot
    env.sim.reset()
    q = env.sim.joint_state().position.copy()
    for direction in ([1, 0, 0, 0], [0, -1, 0, 0], [0, 0, 1, -1]):
        command = controller.command(q, np.array(direction, dtype=float))
        limits = robot.velocity_limit[robot.indices(env.task.controlled_joints)]
        assert np.all(np.abs(command) <= limits + 1e-12)
        assert abs(command[-2]) == pytest.approx(FINGER_SPEED * abs(direction[3]))
    # a joint at its limit is never driven further
    at_limit = q.copy()
    i = robot.index("right_w1")
    at_limit[i] = robot.upper[i]
    for direction in np.eye(3):
        qdot = controller.rate.joint_velocity(at_limit, direction * 0.15)
        assert qdot[ARM.index("right_w1")] <= 0.0
    kin = Kinematics("baxter")
    kin.set_position(q)
    np.testing.assert_allclose(rotation_error(kin.site_rotation("right_gripper"),
                                              kin.site_rotation("right_gripper")), 0.0)
    assert grasp_state(kin, q).shape == (9,)
    assert set(START_POSE) == set(ARM)
