"""NAO basket throw: the ball held and released as documented, and scripted throws judged by
where they come down, checked against the projectile computed from the released ball's state.
"""
import math

import numpy as np
import pytest

from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.tasks.nao_basket import NaoBasket
from lff_sim_bridge.tasks.scripted import attempt_states


@pytest.fixture(scope="module")
def sim():
    return Simulation("nao", NaoBasket())


def basket(model):
    """(centre x, rim height, inside lower corner, inside upper corner) from the scene's geoms."""
    near, far = model.geom("basket_near"), model.geom("basket_far")
    right, left = model.geom("basket_right"), model.geom("basket_left")
    bottom = model.geom("basket_bottom")
    lower = np.array([near.pos[0] + near.size[0], right.pos[1] + right.size[1],
                      bottom.pos[2] + bottom.size[2]])
    upper = np.array([far.pos[0] - far.size[0], left.pos[1] - left.size[1],
                      near.pos[2] + near.size[2]])
    return 0.5 * (lower[0] + upper[0]), upper[2], lower, upper


def throw(sim, attempt):
    """Play a throw; (RShoulderPitch at release, ball position and velocity one period after the
    release, the ball's path (n, 3), whether it ever touched the robot)."""
    model, data = sim.model, sim.data
    grip = model.equality("grip").id
    ball = model.body("ball")
    dof = model.jnt_dofadr[ball.jntadr[0]]
    robot = {g for g in range(model.ngeom) if model.geom_bodyid[g] not in (0, ball.id)}
    joint = model.jnt_qposadr[model.joint("RShoulderPitch").id]
    release = free = None
    path, touched_robot = [], False
    for _ in attempt_states(sim, attempt):
        path.append(data.qpos[model.jnt_qposadr[ball.jntadr[0]]:][:3].copy())
        if release is None and not data.eq_active[grip]:
            release = float(data.qpos[joint])
        elif release is not None and free is None:
            free = (path[-1].copy(), data.qvel[dof:dof + 3].copy())
        touched_robot |= any((c.geom1 == ball.geomadr[0] and c.geom2 in robot)
                             or (c.geom2 == ball.geomadr[0] and c.geom1 in robot)
                             for c in data.contact[:data.ncon])
    return release, free, np.array(path), touched_robot


def projectile_crossing(position, velocity, height, g):
    """x [m] where a projectile from (position, velocity) comes down through ``height``."""
    a, b, c = -0.5 * g, velocity[2], position[2] - height
    t = (-b - math.sqrt(b * b - 4 * a * c)) / (2 * a)   # the later root: coming down
    return position[0] + velocity[0] * t


def test_the_ball_starts_in_the_hand_of_the_raised_arm(sim):
    sim.reset()
    model, data = sim.model, sim.data
    grip = model.equality("grip").id
    assert data.eq_active[grip]
    hand = model.eq_obj1id[grip]
    held = data.xpos[hand] + data.xmat[hand].reshape(3, 3) @ model.eq_data[grip, 3:6]
    np.testing.assert_allclose(data.xpos[model.body("ball").id], held, atol=1e-9)
    task, i = sim.task, sim.robot.index("RShoulderPitch")
    assert sim.joint_state().position[i] == task.start_position == -2.0
    # The throw's range (ThrowRefinement's target) lies inside the joint's limits.
    assert sim.robot.lower[i] < task.start_position < task.release_angle < task.end_position \
        < sim.robot.upper[i]
    centre, rim, _, _ = basket(model)
    assert centre == pytest.approx(0.40) and rim == pytest.approx(0.06)


@pytest.mark.parametrize("kind, sign", [("short", -1.0), ("long", 1.0)])
def test_failed_throws_are_scored_by_where_they_come_down(sim, kind, sign):
    release, free, path, touched_robot = throw(sim, sim.task.reference_attempt(kind))
    outcome = sim.outcome()
    assert not outcome.success and outcome.failure_mode == kind
    assert NaoBasket.release_angle <= release < NaoBasket.release_angle + 0.02
    centre, rim, _, _ = basket(sim.model)
    g = -sim.model.opt.gravity[2]
    miss = projectile_crossing(*free, rim, g) - centre
    assert math.copysign(1.0, miss) == sign
    assert -math.log(outcome.reward) == pytest.approx(abs(miss), abs=0.01)
    assert 0.0 < outcome.reward < 1.0
    assert not touched_robot


def test_throw_in_the_window_lands_in_the_basket(sim):
    _, _, path, touched_robot = throw(sim, sim.task.reference_attempt("success"))
    outcome = sim.outcome()
    assert outcome.success and outcome.reward == 1.0 and outcome.time < NaoBasket.timeout
    _, _, lower, upper = basket(sim.model)
    assert np.all(path[-1] > lower) and np.all(path[-1] < upper)
    assert not touched_robot
