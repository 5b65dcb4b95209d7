"""UR5 peg-in-hole ([HDM20] Sect. IV): the start pose, the wrist and the monitor's verdicts, the
teaching scene's mocap device, the kinematics the controllers stand on."""
import numpy as np
import pytest

from lff_sim_bridge.kinematics import ArmKinematics, ResolvedRate
from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.tasks.peg_in_hole import (FLANGE_TO_TIP, HOLE_AXIS, HOLE_BOTTOM, HOLE_TOP,
                                              START_JOINTS, START_TIP, PegInHole)

KIN = ArmKinematics("ur5", "tool0")


def _sim(clearance=None, tip_xy=None, height=0.02):
    task = PegInHole(clearance)
    sim = Simulation("ur5", task, control_rate=100.0)
    if tip_xy is not None:
        _, rotation = KIN.pose(sim.joint_state().position)
        q = KIN.inverse([*tip_xy, HOLE_TOP + height + FLANGE_TO_TIP], rotation,
                        sim.joint_state().position)
        sim.reset(initial_position=q)
    return sim, task


def _descend(sim, speed=0.01, seconds=6.0):
    _, rotation = KIN.pose(sim.joint_state().position)
    servo = ResolvedRate.for_arm(KIN, rotation, period=sim.control_period)
    for _ in range(int(seconds / sim.control_period)):
        sim.step(servo.joint_velocity(sim.joint_state().position, [0.0, 0.0, -speed]))
        if sim.outcome() is not None:
            break
    return sim.outcome()


def test_start_pose_puts_the_tip_at_its_start_with_the_wrist_at_rest():
    sim, task = _sim()
    tip, quaternion = sim.tracked_pose()
    assert np.allclose(tip, START_TIP, atol=1e-6)
    assert abs(quaternion[0]) == pytest.approx(1.0, abs=1e-6)       # the peg is vertical
    flange, _ = KIN.pose([START_JOINTS[j] for j in KIN.robot.joint_names])
    assert flange[2] - tip[2] == pytest.approx(FLANGE_TO_TIP, abs=1e-6)
    assert sim.data.ncon == 0
    assert np.allclose(task.error(sim.model, sim.data), np.subtract(START_TIP, HOLE_BOTTOM),
                       atol=1e-6)


def test_an_aligned_peg_inserts_and_one_on_the_rim_does_not():
    sim, _ = _sim(tip_xy=HOLE_AXIS)
    outcome = _descend(sim)
    assert outcome.success and "inserted" in outcome.note
    sim, task = _sim(tip_xy=(HOLE_AXIS[0] + 0.001, HOLE_AXIS[1]), height=0.003)
    outcome = _descend(sim, seconds=1.5)
    assert outcome is None                            # pressing on the rim, no verdict yet
    assert task.error(sim.model, sim.data)[2] > 0.015  # still at the hole's mouth


def test_the_wrist_tilts_when_the_peg_is_pushed_sideways_on_contact():
    sim, _ = _sim(tip_xy=(HOLE_AXIS[0], HOLE_AXIS[1] - 0.01), height=0.001)
    _, rotation = KIN.pose(sim.joint_state().position)
    servo = ResolvedRate.for_arm(KIN, rotation, period=sim.control_period)
    for velocity in ([0, 0, -0.005],) * 60 + ([0, 0.01, 0],) * 50:
        sim.step(servo.joint_velocity(sim.joint_state().position, velocity))
    tilt = sim.data.qpos[sim.model.joint("wrist/rx").qposadr[0]]
    assert abs(tilt) > 0.003                          # the tip lags, the peg tilts


def test_leaving_the_workspace_ends_the_trial():
    sim, _ = _sim()
    _, rotation = KIN.pose(sim.joint_state().position)
    servo = ResolvedRate.for_arm(KIN, rotation, period=sim.control_period)
    for _ in range(400):
        sim.step(servo.joint_velocity(sim.joint_state().position, [0.0, 0.0, 0.05]))
        if sim.outcome() is not None:
            break
    assert sim.outcome().failure_mode == "left_workspace"


def test_teaching_scene_device_follows_its_mocap_hand():
    sim = Simulation("ur5", "peg_in_hole_teach", control_rate=100.0)
    tip, _ = sim.tracked_pose()
    assert np.allclose(tip, START_TIP, atol=1e-6)
    hand = sim.model.body("hand").pos + [0.0, 0.0, 0.01]
    for _ in range(50):
        sim.set_mocap("hand", hand)
        sim.step(np.zeros(1))
    assert sim.tracked_pose()[0][2] == pytest.approx(START_TIP[2] + 0.01, abs=2e-4)
    with pytest.raises(ValueError, match="mocap"):
        sim.set_mocap("device", hand)
    with pytest.raises(ValueError, match="position"):
        sim.set_mocap("hand", [np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="site"):
        sim.site_pose("nope")


def test_jacobian_matches_finite_differences_and_the_servo_keeps_limits():
    q = np.array([START_JOINTS[j] for j in KIN.robot.joint_names])
    jac = KIN.jacobian(q)
    for k in range(6):
        dq = np.zeros(6)
        dq[k] = 1e-6
        fd = (KIN.pose(q + dq)[0] - KIN.pose(q - dq)[0]) / 2e-6
        assert np.allclose(jac[:3, k], fd, atol=1e-6)
    _, rotation = KIN.pose(q)
    servo = ResolvedRate.for_arm(KIN, rotation, period=0.01)
    qdot = servo.joint_velocity(q, [0.01, -0.02, 0.005])
    assert np.allclose(jac[:3] @ qdot, [0.01, -0.02, 0.005], atol=1e-5)
    fast = servo.joint_velocity(q, [50.0, 0.0, 0.0])
    assert np.all(np.abs(fast) <= KIN.robot.velocity_limit + 1e-12)
    with pytest.raises(ValueError, match="linear_velocity"):
        servo.joint_velocity(q, [np.nan, 0.0, 0.0])
