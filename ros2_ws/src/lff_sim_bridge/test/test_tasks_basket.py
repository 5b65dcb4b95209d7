"""WAM Basket: the catapult scene, a launch that grows smoothly with the hand's speed, and
scripted attempts judged as documented (000 Sect. 4.3: reward exp(-|y|)).

Heights are checked against the scene's geometry and the ball's recorded trajectory, not
against the monitor's own bookkeeping.
"""
import math

import mujoco
import numpy as np
import pytest

from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.tasks.basket import Basket
from lff_sim_bridge.tasks.scripted import play, rollout


@pytest.fixture(scope="module")
def sim():
    return Simulation("wam", Basket())


def geom_box(model, name):
    geom = model.geom(name)
    return geom.pos - geom.size, geom.pos + geom.size


def record(sim, attempt):
    """Play an attempt; the ball's centre per period [m] (n, 3), the lever's angular velocity
    [rad/s] (n,) and the scene geoms the robot touched."""
    model, data = sim.model, sim.data
    ball = model.body("ball").id
    lever = model.jnt_dofadr[model.joint("lever").id]
    robot = {g for g in range(model.ngeom) if model.geom(g).name.startswith("wam/")}
    path, spin, touched = [], [], set()
    for _ in rollout(sim, attempt):
        path.append(data.xpos[ball].copy())
        spin.append(data.qvel[lever])
        for c in data.contact[:data.ncon]:
            if (c.geom1 in robot) != (c.geom2 in robot):
                touched.add(model.geom(c.geom2 if c.geom1 in robot else c.geom1).name)
    return np.array(path), np.array(spin), touched


def test_the_palm_starts_on_the_pad_and_the_ball_in_the_cup(sim):
    sim.reset()
    model, data = sim.model, sim.data
    gap = mujoco.mj_geomDistance(model, data, model.geom("wam/palm").id, model.geom("pad").id,
                                 0.05, None)
    assert 0.0 <= gap <= 0.002
    cup_low, cup_high = (data.geom_xpos[model.geom("cup").id] - model.geom("cup").size,
                         data.geom_xpos[model.geom("cup").id] + model.geom("cup").size)
    ball = data.xpos[model.body("ball").id]
    assert cup_low[0] < ball[0] < cup_high[0] and ball[2] > cup_high[2]
    # Nothing of the arm is within reach of the wall or the basket.
    wall_face = geom_box(model, "wall")[0][0]
    basket_front = geom_box(model, "basket_front")[0][0]
    assert data.geom_xpos[model.geom("wam/palm").id][0] + 0.04 + 0.1 < basket_front < wall_face


def test_launch_speed_grows_smoothly_with_the_peak_velocity(sim):
    task = sim.task
    peaks = np.linspace(0.9, 1.5, 7)
    spins = []
    for peak in peaks:
        path, spin, _ = record(sim, task.attempt(peak))
        spins.append(spin.max())
    spins = np.array(spins)
    assert np.all(np.diff(spins) > 0)
    # The lever leaves the palm at about the same point of every profile: its speed is a
    # straight line of the peak velocity, without the jumps a chattering contact gives.
    slope, intercept = np.polyfit(peaks, spins, 1)
    np.testing.assert_allclose(spins, slope * peaks + intercept, rtol=0.01)


def test_too_slow_attempt_falls_under_the_basket(sim):
    path, _, touched = record(sim, sim.task.reference_attempt("under"))
    outcome = sim.outcome()
    assert not outcome.success and outcome.failure_mode == "under"
    lip = geom_box(sim.model, "basket_front")[1][2]
    radius = sim.model.geom("ball").size[0]
    # It drops onto the floor: the ball's centre one radius above the floor, y = r - lip.
    assert "floor" in outcome.note and path[:, 0].max() < geom_box(sim.model, "wall")[0][0]
    assert outcome.reward == pytest.approx(math.exp(-(lip - radius)), rel=0.01)
    assert touched == {"pad"}


def test_too_fast_attempt_hits_the_wall_above_the_basket(sim):
    path, _, touched = record(sim, sim.task.reference_attempt("over"))
    outcome = sim.outcome()
    assert not outcome.success and outcome.failure_mode == "over"
    lip = geom_box(sim.model, "basket_front")[1][2]
    contact_x = geom_box(sim.model, "wall")[0][0] - sim.model.geom("ball").size[0]
    k = int(np.argmax(path[:, 0] >= contact_x))   # the ball reaches the wall
    height = np.interp(contact_x, path[k - 1:k + 1, 0], path[k - 1:k + 1, 2])
    assert height > lip
    assert -math.log(outcome.reward) == pytest.approx(height - lip, abs=0.01)
    assert touched == {"pad"}


def test_attempt_in_the_window_puts_the_ball_in_the_basket(sim):
    path, _, touched = record(sim, sim.task.reference_attempt("success"))
    outcome = sim.outcome()
    assert outcome.success and outcome.reward == 1.0 and outcome.time < Basket.timeout
    model = sim.model
    radius = model.geom("ball").size[0]
    x_low = geom_box(model, "basket_front")[1][0]
    x_high = geom_box(model, "wall")[0][0]
    y_low = geom_box(model, "basket_right")[1][1]
    y_high = geom_box(model, "basket_left")[0][1]
    floor = geom_box(model, "basket_bottom")[1][2]
    x, y, z = path[-1]
    assert x_low + radius - 1e-3 <= x <= x_high - radius + 1e-3
    assert y_low < y < y_high and z == pytest.approx(floor + radius, abs=2e-3)
    assert touched == {"pad"}


def test_window_survives_small_timing_changes_and_is_well_inside_the_velocity_limit(sim):
    task = sim.task
    centre = 0.5 * sum(task.success_window)
    for factor in (0.98, 1.02):
        assert play(sim, task.attempt(centre * factor)).success
    assert task.success_window[1] <= 0.72 * sim.robot.velocity_limit[sim.robot.index(task.joint)]
