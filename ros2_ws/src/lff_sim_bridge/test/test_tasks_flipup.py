"""WAM FlipUp: the scene as the task describes it, and scripted attempts judged as documented.

The block's tilt is recomputed here from its free joint's quaternion with scipy's Rotation, and
its rate by finite differences, independently of the monitor's rotation-matrix reading; where a
motion meets the block is read from the contacts, its speed there from the closed-form
minimum-jerk profile (solved with scipy's brentq).
"""
import math

import mujoco
import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.tasks.flipup import RATE_SCALE, FlipUp
from lff_sim_bridge.tasks.scripted import Attempt, minimum_jerk, play, attempt_states

HAND = ("wam/wrist_pitch_ball", "wam/wrist_yaw_housing", "wam/palm", "wam/forearm")


@pytest.fixture(scope="module")
def sim():
    return Simulation("wam", FlipUp())


def tilt(sim):
    """phi [rad]: the block's pivot-to-near-end direction (its local -x) from the vertical."""
    adr = sim.model.jnt_qposadr[sim.model.joint("block").id]
    w, x, y, z = sim.data.qpos[adr + 3:adr + 7]
    near = Rotation.from_quat([x, y, z, w]).apply([-1.0, 0.0, 0.0])
    return math.atan2(-near[0], near[2])


def record(sim, attempt):
    """Play an attempt; time [s], tilt [rad], the joint's position [rad] and velocity [rad/s]
    per period, and {robot geom touching the block: first time [s]}."""
    model, data = sim.model, sim.data
    block = model.geom("block").id
    joint = sim.robot.index(sim.task.joint)
    times, phis, q, qdot, touched = [], [], [], [], {}
    for state in attempt_states(sim, attempt):
        times.append(state.time)
        phis.append(tilt(sim))
        q.append(state.position[joint])
        qdot.append(state.velocity[joint])
        for c in data.contact[:data.ncon]:
            if block in (c.geom1, c.geom2):
                other = model.geom(c.geom2 if c.geom1 == block else c.geom1).name
                if other.startswith("wam/"):
                    touched.setdefault(other, state.time)
    return (np.array(times), np.array(phis), np.array(q), np.array(qdot), touched)


def speed_at(task, q, end, peak):
    """The minimum-jerk profile's speed [rad/s] where it passes ``q`` on its way to ``end``."""
    fraction = (task.start_position - q) / (task.start_position - end)
    s = brentq(lambda s: 10 * s**3 - 15 * s**4 + 6 * s**5 - fraction, 0.0, 1.0)
    return peak * 30 * s**2 * (1 - s)**2 / 1.875


def test_the_hand_starts_well_below_the_protruding_end_and_clear_of_everything(sim):
    sim.reset()
    model, data = sim.model, sim.data
    block, bench = model.geom("block"), model.geom("bench")
    bench_edge = bench.pos[0] - bench.size[0]
    near_end = data.geom_xpos[block.id][0] - block.size[0]
    assert near_end < bench_edge < data.geom_xpos[block.id][0] - 0.01   # protrudes, rests
    for name in HAND:
        assert mujoco.mj_geomDistance(model, data, model.geom(name).id, block.id, 0.5,
                                      None) >= 0.1, name
        assert mujoco.mj_geomDistance(model, data, model.geom(name).id, bench.id, 0.5,
                                      None) >= 0.005, name
    robot = [model.geom(g).name.startswith("wam/") for g in range(model.ngeom)]
    # nothing of the arm touches anything (the upper arm clears the shoulder column too)
    assert not any(robot[c.geom1] or robot[c.geom2] for c in data.contact[:data.ncon])
    assert sim.joint_state().position[sim.robot.index(FlipUp.controlled_joints[0])] == 1.66


def test_the_palm_meets_the_block_on_its_way_up_near_the_peak_speed_without_stalling(sim):
    task = sim.task
    attempt = task.reference_attempt("success")
    times, phi, q, qdot, touched = record(sim, attempt)
    assert set(touched) == {"wam/palm"}
    k = int(np.searchsorted(times, touched["wam/palm"] - 1e-9))
    travelled = (task.start_position - q[k]) / (task.start_position - task.end_position)
    assert 0.25 <= travelled <= 0.5
    assert phi[k - 1] > math.radians(89.9)   # lying until the palm arrives
    command = minimum_jerk(task.start_position, task.end_position, attempt.duration,
                           sim.control_period)
    assert abs(command[k]) >= 0.9 * attempt.peak_velocity(task.start_position)
    # While the palm lifts the block (until it lies 30 deg up) the joint follows its command:
    # the 12 g block does not slow the arm.
    lift = int(np.argmax(phi[k:] < math.radians(60)))
    assert lift > 10   # periods
    np.testing.assert_allclose(qdot[k:k + lift], command[k:k + lift], rtol=0.05)


def test_the_outcome_follows_the_speed_at_contact_not_the_peak(sim):
    task = sim.task
    contact = 1.4996   # where the palm's rim reaches the block's underside
    centre = 0.5 * sum(task.success_window)
    target = speed_at(task, contact, task.end_position, centre)
    # Motions to other ends meet the block at the window centre's speed with peaks that range
    # over more than the window's width: all succeed.
    peaks = []
    for end in (1.0, 1.1, 1.3):
        peak = brentq(lambda p: speed_at(task, contact, end, p) - target, 0.1, 5.0)
        peaks.append(peak)
        assert play(sim, Attempt.with_peak(task.start_position, end, peak)).success, end
    assert max(peaks) - min(peaks) > task.success_window[1] - task.success_window[0]
    # The fastest of them, ending at the task's end instead, meets it too fast.
    outcome = play(sim, task.attempt(max(peaks)))
    assert outcome.failure_mode == "too_much"


def test_too_slow_attempt_falls_back(sim):
    times, phi, _, _, touched = record(sim, sim.task.reference_attempt("too_little"))
    outcome = sim.outcome()
    assert not outcome.success and outcome.failure_mode == "too_little"
    closest = np.abs(phi).min()
    block = sim.model.geom("block").size
    assert closest > math.atan2(block[2], block[0])   # never past its balance point
    assert outcome.reward == pytest.approx(math.exp(-closest), rel=1e-3)
    assert 0.0 < outcome.reward < 1.0
    assert phi[-1] > math.radians(85)   # lying again as it started
    assert f"{math.degrees(closest):.1f} deg" in outcome.note
    assert set(touched) == {"wam/palm"}


def test_too_fast_attempt_topples_and_is_scored_by_the_rate_at_upright(sim):
    times, phi, _, _, touched = record(sim, sim.task.reference_attempt("too_much"))
    outcome = sim.outcome()
    assert not outcome.success and outcome.failure_mode == "too_much"
    k = int(np.argmax(phi <= 0.0))   # first upright instant
    rate = abs((phi[k + 1] - phi[k - 1]) / (times[k + 1] - times[k - 1]))
    # exp(-|phidot| / 6): a toppled block scores on the scale of a fall-back, not 1e-13
    assert -math.log(outcome.reward) * RATE_SCALE == pytest.approx(rate, rel=0.05)
    assert math.exp(-math.pi) < outcome.reward < 1.0
    assert phi[-1] < math.radians(-45)
    assert set(touched) == {"wam/palm"}


def test_attempt_in_the_window_stands_the_block_up_for_a_second(sim):
    times, phi, _, _, touched = record(sim, sim.task.reference_attempt("success"))
    outcome = sim.outcome()
    assert outcome.success and outcome.failure_mode == "" and outcome.reward == 1.0
    upright = np.abs(phi) <= math.radians(10)
    assert upright[-1] and times[-1] == pytest.approx(outcome.time)
    # Upright for at least the last second (it came to rest within 10 deg and stayed).
    assert np.all(upright[times >= outcome.time - 1.0])
    adr = sim.model.jnt_dofadr[sim.model.joint("block").id]
    assert np.linalg.norm(sim.data.qvel[adr:adr + 6]) < 0.2
    assert outcome.time < FlipUp.timeout
    assert set(touched) == {"wam/palm"}


@pytest.mark.parametrize("end, lifted", [(1.45, True), (1.55, False)])
def test_a_hand_that_stops_under_or_short_of_the_block_is_judged_before_the_timeout(
        sim, end, lifted):
    task = sim.task
    times, phi, _, qdot, touched = record(sim, Attempt.with_peak(task.start_position, end, 0.5))
    outcome = sim.outcome()
    assert outcome.failure_mode == "too_little" and outcome.time < task.timeout - 1.0
    assert abs(qdot[-1]) < 0.05   # the hand had stopped
    closest = np.abs(phi).min()
    assert outcome.reward == pytest.approx(math.exp(-closest), rel=1e-3)
    if lifted:   # held up by the palm, short of its balance point
        assert set(touched) == {"wam/palm"} and math.radians(45) < phi[-1] < math.radians(85)
    else:
        assert not touched and closest == pytest.approx(math.pi / 2, abs=0.01)
