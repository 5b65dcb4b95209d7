"""WAM Basket: the catapult scene, a launch decided around the middle of the motion that grows
smoothly with the hand's speed, and scripted attempts judged as documented ([GB12] Sect. 4.3:
reward exp(-|y|)).

Heights are checked against the scene's geometry and the ball's recorded trajectory, not
against the monitor's own bookkeeping.
"""
import math

import mujoco
import numpy as np
import pytest

from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.tasks.basket import Basket
from lff_sim_bridge.tasks.scripted import attempt_states, minimum_jerk


@pytest.fixture(scope="module")
def sim():
    return Simulation("wam", Basket())


def geom_box(model, name):
    geom = model.geom(name)
    return geom.pos - geom.size, geom.pos + geom.size


def record(sim, attempt):
    """Play an attempt; the ball's centre per period [m] (n, 3), the lever's angular velocity
    [rad/s] (n,), whether the palm's push was on (n,) and the scene geoms the robot touched."""
    model, data = sim.model, sim.data
    ball = model.body("ball").id
    lever = model.jnt_dofadr[model.joint("lever").id]
    push = model.equality("push").id
    robot = {g for g in range(model.ngeom) if model.geom(g).name.startswith("wam/")}
    path, spin, pushing, touched = [], [], [], set()
    for _ in attempt_states(sim, attempt):
        path.append(data.xpos[ball].copy())
        spin.append(data.qvel[lever])
        pushing.append(bool(data.eq_active[push]))
        for c in data.contact[:data.ncon]:
            if (c.geom1 in robot) != (c.geom2 in robot):
                touched.add(model.geom(c.geom2 if c.geom1 in robot else c.geom1).name)
    return np.array(path), np.array(spin), np.array(pushing), touched


def wall_height(sim, path):
    """Height [m] of the ball's centre where its path first reaches the wall."""
    contact_x = geom_box(sim.model, "wall")[0][0] - sim.model.geom("ball").size[0]
    k = int(np.argmax(path[:, 0] >= contact_x))
    assert k > 0, "the ball never reached the wall"
    return np.interp(contact_x, path[k - 1:k + 1, 0], path[k - 1:k + 1, 2])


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


def test_the_lever_leaves_the_palm_around_the_middle_of_the_motion(sim):
    task = sim.task
    for kind in task.attempt_peaks:
        attempt = task.reference_attempt(kind)
        _, spin, pushing, touched = record(sim, attempt)
        periods = attempt.duration / sim.control_period
        # the push engages at once (the palm starts on the pad) and lets go near mid-time,
        # once: the lever is fastest just before, while the hand is near its peak speed
        on = np.flatnonzero(pushing)
        assert on[0] < 0.1 * periods and np.all(np.diff(on) == 1), kind
        assert 0.4 * periods < on[-1] < 0.55 * periods, kind
        fastest = int(np.argmax(spin))
        assert 0.35 * periods < fastest <= on[-1] + 1, kind
        command = minimum_jerk(task.start_position, task.end_position, attempt.duration,
                               sim.control_period)
        assert command[fastest] >= 0.85 * command.max(), kind
        assert touched <= {"pad"}, kind   # the palm follows through past the pad


def test_launch_speed_grows_smoothly_with_the_peak_velocity(sim):
    task = sim.task
    peaks = np.linspace(0.9, 1.5, 7)
    spins = np.array([record(sim, task.attempt(peak))[1].max() for peak in peaks])
    assert np.all(np.diff(spins) > 0)
    # The lever leaves the palm at about the same point of every profile: its speed is a
    # straight line of the peak velocity, without the jumps a chattering contact gives.
    slope, intercept = np.polyfit(peaks, spins, 1)
    np.testing.assert_allclose(spins, slope * peaks + intercept, rtol=0.01)


def test_too_slow_attempt_never_launches_the_ball_and_scores_as_on_the_floor(sim):
    path, _, _, touched = record(sim, sim.task.reference_attempt("under"))
    outcome = sim.outcome()
    assert not outcome.success and outcome.failure_mode == "under"
    model = sim.model
    # the ball stays in the cup: never past the pivot, back on the cup when it is judged
    assert path[:, 0].max() < model.body("lever").pos[0]
    cup = sim.data.geom_xpos[model.geom("cup").id]
    assert abs(path[-1][0] - cup[0]) < model.geom("cup").size[0]
    lip = geom_box(model, "basket_front")[1][2]
    assert outcome.reward == pytest.approx(math.exp(-(lip - model.geom("floor").pos[2])))
    assert "came to rest on the catapult" in outcome.note
    assert touched <= {"pad"}


@pytest.mark.parametrize("kind, peak", [("under", 1.0), ("over", None)])
def test_a_ball_that_reaches_the_wall_is_scored_by_its_height_there(sim, kind, peak):
    task = sim.task
    attempt = task.attempt(peak) if peak else task.reference_attempt(kind)
    path, _, _, touched = record(sim, attempt)
    outcome = sim.outcome()
    assert not outcome.success and outcome.failure_mode == kind
    lip = geom_box(sim.model, "basket_front")[1][2]
    height = wall_height(sim, path)
    assert (height > lip) == (kind == "over")
    assert -math.log(outcome.reward) == pytest.approx(abs(height - lip), abs=0.01)
    assert touched <= {"pad"}


def test_attempt_in_the_window_puts_the_ball_in_the_basket(sim):
    path, _, _, touched = record(sim, sim.task.reference_attempt("success"))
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
    assert touched <= {"pad"}
