"""WAM FlipUp: the scene as the task describes it, and scripted attempts judged as documented.

The block's tilt is recomputed here from its free joint's quaternion with scipy's Rotation, and
its rate by finite differences, independently of the monitor's rotation-matrix reading.
"""
import math

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.tasks.flipup import RATE_SCALE, FlipUp
from lff_sim_bridge.tasks.scripted import play, rollout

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


def record(sim, kind):
    """Play the task's reference attempt; time [s], tilt [rad] and the geoms the robot touched."""
    task = sim.task
    robot = {g for g in range(sim.model.ngeom) if sim.model.geom(g).name.startswith("wam/")}
    times, phis, touched = [], [], set()
    for state in rollout(sim, task.reference_attempt(kind)):
        times.append(state.time)
        phis.append(tilt(sim))
        for c in sim.data.contact[:sim.data.ncon]:
            if (c.geom1 in robot) != (c.geom2 in robot):
                touched.add(sim.model.geom(c.geom2 if c.geom1 in robot else c.geom1).name)
    return np.array(times), np.array(phis), touched


def test_the_hand_starts_just_under_the_protruding_end(sim):
    sim.reset()
    model, data = sim.model, sim.data
    block, bench = model.geom("block"), model.geom("bench")
    bench_edge = bench.pos[0] - bench.size[0]
    near_end = data.geom_xpos[block.id][0] - block.size[0]
    assert near_end < bench_edge < data.geom_xpos[block.id][0] - 0.03   # protrudes, rests
    gap = mujoco.mj_geomDistance(model, data, model.geom("wam/wrist_pitch_ball").id, block.id,
                                 0.05, None)
    assert 0.0 <= gap <= 0.002
    for name in HAND:
        clearance = mujoco.mj_geomDistance(model, data, model.geom(name).id, bench.id, 0.05,
                                           None)
        assert clearance >= 0.005, name
    assert sim.joint_state().position[sim.robot.index(FlipUp.controlled_joints[0])] == 1.75


def test_too_slow_attempt_falls_back(sim):
    times, phi, touched = record(sim, "too_little")
    outcome = sim.outcome()
    assert not outcome.success and outcome.failure_mode == "too_little"
    closest = np.abs(phi).min()
    block = sim.model.geom("block").size
    assert closest > math.atan2(block[2], block[0])   # never past its balance point
    assert outcome.reward == pytest.approx(math.exp(-closest), rel=1e-3)
    assert 0.0 < outcome.reward < 1.0
    assert phi[-1] > math.radians(85)   # lying again as it started
    assert f"{math.degrees(closest):.1f} deg" in outcome.note
    assert touched == {"block"}


def test_too_fast_attempt_topples_and_is_scored_by_the_rate_at_upright(sim):
    times, phi, touched = record(sim, "too_much")
    outcome = sim.outcome()
    assert not outcome.success and outcome.failure_mode == "too_much"
    k = int(np.argmax(phi <= 0.0))   # first upright instant
    rate = abs((phi[k + 1] - phi[k - 1]) / (times[k + 1] - times[k - 1]))
    assert -math.log(outcome.reward) / RATE_SCALE == pytest.approx(rate, rel=0.05)
    assert 0.0 < outcome.reward < 1.0
    assert phi[-1] < math.radians(-45)
    assert touched == {"block"}


def test_attempt_in_the_window_stands_the_block_up_for_a_second(sim):
    times, phi, touched = record(sim, "success")
    outcome = sim.outcome()
    assert outcome.success and outcome.failure_mode == "" and outcome.reward == 1.0
    upright = np.abs(phi) <= math.radians(10)
    assert upright[-1] and times[-1] == pytest.approx(outcome.time)
    # Upright for at least the last second (it came to rest within 10 deg and stayed).
    assert np.all(upright[times >= outcome.time - 1.0])
    adr = sim.model.jnt_dofadr[sim.model.joint("block").id]
    assert np.linalg.norm(sim.data.qvel[adr:adr + 6]) < 0.2
    assert outcome.time < FlipUp.timeout
    assert touched == {"block"}


def test_window_survives_small_timing_changes_and_is_well_inside_the_velocity_limit(sim):
    task = sim.task
    centre = 0.5 * sum(task.success_window)
    for factor in (0.98, 1.02):
        assert play(sim, task.attempt(centre * factor)).success
    limit = sim.robot.velocity_limit[sim.robot.index(task.joint)]
    assert task.success_window[1] <= 0.72 * limit
