"""The simulation core: holding, velocity tracking, effort limits, teach mode, determinism and
the validation of its inputs."""
import math

import numpy as np
import pytest

from lff_sim_bridge.robot import ROBOT_NAMES
from lff_sim_bridge.sim import Simulation

G = 9.81  # MuJoCo's default gravity [m/s^2]
RATE = 500.0  # [Hz]


def _run(sim, command, steps):
    """Positions and velocities of all reported joints over ``steps`` periods, (steps, n)."""
    states = [sim.step(command) for _ in range(steps)]
    return (np.array([s.position for s in states]), np.array([s.velocity for s in states]),
            np.array([s.effort for s in states]))


@pytest.mark.parametrize("robot", ROBOT_NAMES)
def test_gravity_compensated_robot_holds_its_home_pose_for_2_s(robot):
    sim = Simulation(robot)
    home = sim.joint_state().position.copy()
    positions, _, _ = _run(sim, np.zeros(len(sim.controlled_joints)), int(2.0 * RATE))
    drift = np.abs(positions - home).max(axis=0)
    assert sim.time == pytest.approx(2.0)
    assert np.all(drift < 1e-3), dict(zip(sim.joint_names, drift))


@pytest.mark.parametrize("robot", ROBOT_NAMES)
def test_each_joint_tracks_a_half_radian_per_second_step(robot):
    # 0.5 rad/s on one joint at a time (towards the middle of its range) for 0.3 s, the others
    # commanded to hold. After a 0.1 s rise: velocity error and position lag against the
    # integrated command stay small, and the held joints stay put. A gripper finger (a slide
    # joint, 40 mm of travel) gets a quarter of its 0.1 m/s limit instead.
    sim = Simulation(robot)
    limits = sim.robot
    for k, joint in enumerate(sim.controlled_joints):
        start = sim.reset()
        i = limits.index(joint)
        sign = 1.0 if start[k] < 0.5 * (limits.lower[i] + limits.upper[i]) else -1.0
        command = np.zeros(len(sim.controlled_joints))
        command[k] = sign * (0.25 * limits.velocity_limit[i] if joint in limits.prismatic
                             else 0.5)
        positions, velocities, _ = _run(sim, command, int(0.3 * RATE))
        t = np.arange(1, len(positions) + 1) / RATE
        settled = t > 0.1
        velocity_error = np.abs(velocities[settled, i] - command[k])
        lag = np.abs(positions[settled, i] - (start[k] + command[k] * t[settled]))
        assert velocity_error.mean() < 0.01 and velocity_error.max() < 0.05, joint
        assert lag.max() < 5e-3, joint
        held = [limits.index(j) for j in sim.controlled_joints if j != joint]
        moved = np.abs(positions[:, held] - positions[0, held]).max()
        assert moved < 1e-2, joint


def test_nao_right_hip_follows_the_left_hip():
    sim = Simulation("nao")
    left, right = sim.robot.index("LHipYawPitch"), sim.robot.index("RHipYawPitch")
    command = np.zeros(len(sim.controlled_joints))
    command[sim.controlled_joints.index("LHipYawPitch")] = -1.0
    positions, _, _ = _run(sim, command, 150)
    assert positions[-1, left] == pytest.approx(-0.3, abs=0.01)
    assert np.abs(positions[:, right] - positions[:, left]).max() < 2e-3
    assert "RHipYawPitch" not in sim.controlled_joints
    with pytest.raises(ValueError, match="RHipYawPitch follows LHipYawPitch"):
        Simulation("nao", controlled_joints=["RHipYawPitch"])


def test_command_is_clipped_to_the_velocity_limit():
    sim = Simulation("wam", controlled_joints=["wam/wrist_yaw_joint"])
    i = sim.robot.index("wam/wrist_yaw_joint")
    _, velocities, _ = _run(sim, [-10.0], 200)
    assert velocities[:, i].min() == pytest.approx(-2.0, abs=0.02)
    assert velocities[100:, i] == pytest.approx(-2.0, abs=0.02)


def test_servo_torque_is_effort_limited():
    # Full speed from rest asks the elbow servo for more than its 30 N m: the motor torque
    # (servo plus gravity compensation) saturates at the limit and never exceeds it.
    sim = Simulation("wam", controlled_joints=["wam/elbow_pitch_joint"])
    i = sim.robot.index("wam/elbow_pitch_joint")
    _, _, efforts = _run(sim, [-2.0], 100)
    assert np.abs(efforts[:, i]).max() == pytest.approx(30.0, abs=1e-9)


def _wam_gravity_torques(sim):
    """Weight torques about the shoulder and elbow pitch axes (both along world y at base yaw 0)
    summed by hand over the links' centres of mass: tau_y = sum m g (x_com - x_axis)."""
    data, model = sim.data, sim.model
    torques = []
    for joint, first_link in (("wam/shoulder_pitch_joint", "wam/shoulder_pitch_link"),
                              ("wam/elbow_pitch_joint", "wam/forearm_link")):
        axis_x = data.xanchor[model.joint(joint).id][0]
        links = range(model.body(first_link).id, model.nbody)
        torques.append(sum(model.body_mass[b] * G * (data.xipos[b][0] - axis_x) for b in links))
    return np.array(torques)


def test_effort_reports_the_gravity_compensation_torque():
    sim = Simulation("wam")
    state = sim.step()
    idx = sim.robot.indices(["wam/shoulder_pitch_joint", "wam/elbow_pitch_joint"])
    np.testing.assert_allclose(state.effort[idx], -_wam_gravity_torques(sim), rtol=1e-6)


def test_without_gravity_compensation_the_servo_carries_the_weight():
    sim = Simulation("wam", gravity_compensation=False)
    home = sim.joint_state().position.copy()
    positions, _, efforts = _run(sim, None, int(2.0 * RATE))
    idx = sim.robot.indices(["wam/shoulder_pitch_joint", "wam/elbow_pitch_joint"])
    np.testing.assert_allclose(efforts[-1, idx], -_wam_gravity_torques(sim), rtol=1e-3)
    sag = np.abs(positions[-1] - home)
    assert 1e-4 < sag.max() < 0.02


def test_step_none_repeats_the_last_command():
    a = Simulation("ur5")
    b = Simulation("ur5")
    command = np.linspace(-0.3, 0.3, 6)
    a.step(command)
    b.step(command)
    for _ in range(20):
        sa, sb = a.step(None), b.step(command)
    np.testing.assert_array_equal(sa.position, sb.position)
    assert Simulation("ur5").step(None).velocity == pytest.approx(np.zeros(6), abs=1e-12)


def test_same_seed_and_commands_give_bit_identical_states():
    commands = np.random.default_rng(7).uniform(-1.0, 1.0, size=(300, 7))

    def trajectory():
        sim = Simulation("wam", seed=3)
        return np.array([np.concatenate([(s := sim.step(c)).position, s.velocity, s.effort])
                         for c in commands])

    np.testing.assert_array_equal(trajectory(), trajectory())


def test_joint_state_sample_reports_every_joint():
    sim = Simulation("nao")
    state = sim.step()
    assert state.names == sim.joint_names and len(state.names) == 26
    assert state.position.shape == state.velocity.shape == state.effort.shape == (26,)
    assert state.time == pytest.approx(0.002)


def test_substeps_make_one_control_period_per_step():
    sim = Simulation("wam", control_rate=250.0, timestep=0.001)
    assert sim.control_period == pytest.approx(0.004)
    sim.step()
    assert sim.time == pytest.approx(0.004)
    with pytest.raises(ValueError, match="control_rate: the period 1/300.0 s must be a whole"):
        Simulation("wam", control_rate=300.0, timestep=0.002)
    with pytest.raises(ValueError, match="timestep must be > 0"):
        Simulation("wam", timestep=-1.0)
    with pytest.raises(ValueError, match="hold_gain: expected 0 <= hold_gain < control_rate"):
        Simulation("wam", hold_gain=600.0)


@pytest.mark.parametrize("command, message", [
    ([0.0] * 6, "velocity_command: expected 7 values in the order wam/base_yaw_joint"),
    ([0.0] * 6 + [math.nan], "velocity_command: wam/palm_yaw_joint = nan rad/s is not finite"),
    ([math.inf] + [0.0] * 6, "velocity_command: wam/base_yaw_joint = inf rad/s is not finite"),
])
def test_bad_command_is_a_value_error_and_changes_nothing(command, message):
    sim = Simulation("wam")
    sim.step(np.full(7, 0.2))
    before = sim.joint_state()
    with pytest.raises(ValueError, match=message):
        sim.step(command)
    after = sim.joint_state()
    assert after.time == before.time
    np.testing.assert_array_equal(after.position, before.position)
    reference = Simulation("wam")
    reference.step(np.full(7, 0.2))
    reference.step(None)
    np.testing.assert_array_equal(sim.step(None).position, reference.joint_state().position)


def test_reset_returns_to_home_and_takes_an_initial_position():
    sim = Simulation("wam", controlled_joints=["wam/elbow_pitch_joint", "wam/base_yaw_joint"])
    home = sim.joint_state().position.copy()
    _run(sim, [0.5, 0.5], 100)
    assert sim.reset() == pytest.approx(home[[3, 0]])
    assert sim.time == 0.0
    np.testing.assert_array_equal(sim.joint_state().position, home)
    np.testing.assert_array_equal(sim.joint_state().velocity, np.zeros(7))
    assert sim.reset(initial_position=[1.0, -0.5]) == pytest.approx([1.0, -0.5])
    held = sim.joint_state().position
    assert held[[3, 0]] == pytest.approx([1.0, -0.5])
    np.testing.assert_array_equal(np.delete(held, [3, 0]), np.delete(home, [3, 0]))
    positions, _, _ = _run(sim, None, 500)
    assert np.abs(positions - held).max() < 1e-3
    with pytest.raises(ValueError, match="initial_position: wam/base_yaw_joint = 2.7 rad is "
                                         r"outside its range \[-2.6, 2.6\]"):
        sim.reset(initial_position=[1.0, 2.7])
    with pytest.raises(ValueError, match="initial_position: expected 2 values"):
        sim.reset(initial_position=[1.0])


def test_teach_joints_are_passive_and_gravity_compensated():
    teach = ["wam/shoulder_pitch_joint", "wam/elbow_pitch_joint"]
    sim = Simulation("wam", teach_joints=teach)
    assert sim.controlled_joints == tuple(j for j in sim.joint_names if j not in teach)
    home = sim.joint_state().position.copy()
    positions, _, efforts = _run(sim, None, 500)
    assert np.abs(positions - home).max() < 1e-3
    idx = sim.robot.indices(teach)
    np.testing.assert_allclose(efforts[-1, idx], -_wam_gravity_torques(sim), rtol=1e-6)


def test_guide_torque_spins_a_teach_joint_like_a_damped_rotor():
    # The palm link is a disc on its own axis (cylinder r 0.04 m, 0.069 kg) with a 0.02 kg m^2
    # rotor (armature) and 0.02 N m s joint damping, and every other joint is held: under a
    # constant guide torque tau the palm spins as I w' = tau - b w, so
    # w(t) = tau / b (1 - exp(-b t / I)) with I = m r^2 / 2 + armature.
    tau, b = 0.05, 0.02
    inertia = 0.069 * 0.04**2 / 2 + 0.02
    sim = Simulation("wam", teach_joints=["wam/palm_yaw_joint"])
    i = sim.robot.index("wam/palm_yaw_joint")
    sim.set_guide({"wam/palm_yaw_joint": tau})
    positions, velocities, _ = _run(sim, None, 250)
    t = np.arange(1, 251) / RATE
    np.testing.assert_allclose(velocities[:, i], tau / b * (1 - np.exp(-b * t / inertia)),
                               rtol=0.01, atol=1e-4)
    held = [j for j in range(7) if j != i]
    assert np.abs(positions[:, held] - positions[0, held]).max() < 1e-3
    sim.reset()
    assert sim.data.qfrc_applied.max() == 0.0
    _, velocities, _ = _run(sim, None, 50)
    assert np.abs(velocities[:, i]).max() < 1e-9


def test_guide_only_accepts_teach_joints_and_finite_torques():
    sim = Simulation("wam", teach_joints=["wam/palm_yaw_joint"])
    with pytest.raises(ValueError, match="'wam/elbow_pitch_joint' is not a teach joint"):
        sim.set_guide({"wam/palm_yaw_joint": 0.1, "wam/elbow_pitch_joint": 1.0})
    with pytest.raises(ValueError, match="wam/palm_yaw_joint = nan N m is not finite"):
        sim.set_guide({"wam/palm_yaw_joint": math.nan})
    assert sim.data.qfrc_applied.max() == 0.0  # a rejected call applies nothing


def test_teach_joint_arguments_are_checked():
    with pytest.raises(ValueError, match="cannot be teach joints and controlled joints"):
        Simulation("wam", teach_joints=["wam/palm_yaw_joint"],
                   controlled_joints=["wam/palm_yaw_joint"])
    with pytest.raises(ValueError, match="gravity_compensation=False contradicts teach_joints"):
        Simulation("wam", teach_joints=["wam/palm_yaw_joint"], gravity_compensation=False)
    with pytest.raises(ValueError, match="teach_joints: expected a sequence of joint names"):
        Simulation("wam", teach_joints="wam/palm_yaw_joint")
    with pytest.raises(ValueError, match="controlled_joints: joints listed twice"):
        Simulation("wam", controlled_joints=["wam/palm_yaw_joint", "wam/palm_yaw_joint"])
    with pytest.raises(ValueError, match="'elbow' is not a joint of wam"):
        Simulation("wam", controlled_joints=["elbow"])


def test_period_times_are_the_simulations_time_to_the_bit():
    """A client that counts periods (over DDS) has the sim's time as MuJoCo sums it."""
    from lff_sim_bridge.sim import period_times
    from lff_sim_bridge.tasks.peg_in_hole import PegInHoleTeach

    task = PegInHoleTeach()
    sim = Simulation(task.robot, task, control_rate=100.0)
    times = period_times(200, 100.0, task.timestep)
    seen = [sim.time] + [sim.step(None) and sim.time for _ in range(200)]
    assert times.shape == (201,) and list(times) == seen
    assert times[-1] != 2.0                 # k / rate is not it
    with pytest.raises(ValueError, match="control_rate"):
        period_times(10, 300.0, 0.002)
