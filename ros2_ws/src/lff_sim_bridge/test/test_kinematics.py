"""The one resolved-rate law under both limit policies: the peg-in-hole servo (``"stop"``, UR5)
and the grasp controller's (``"freeze"``, Baxter's right arm, null-space pull)."""
import numpy as np
import pytest

from lff_sim_bridge.grasping import GraspController
from lff_sim_bridge.kinematics import ArmKinematics, Kinematics, ResolvedRate, rotation_error
from lff_sim_bridge.tasks.grasp import ARM, START_POSE, grasp_task
from lff_sim_bridge.tasks.peg_in_hole import START_JOINTS

UR5 = ArmKinematics("ur5", "tool0")
PERIOD = 0.01


def _servo() -> tuple[ResolvedRate, np.ndarray]:
    q0 = np.array([START_JOINTS[j] for j in UR5.robot.joint_names])
    return ResolvedRate.for_arm(UR5, UR5.pose(q0)[1], period=PERIOD), q0


def _grasp() -> tuple[ResolvedRate, np.ndarray]:
    rate = GraspController(grasp_task("cuboid")).rate
    start = rate.kinematics.robot.home.copy()
    start[rate.kinematics.robot.indices(ARM)] = [START_POSE[j] for j in ARM]
    return rate, start


@pytest.fixture(params=["stop", "freeze"])
def law(request):
    """(the law, every joint's start position)."""
    return _servo() if request.param == "stop" else _grasp()


def _random_positions(rate, start, rng, n):
    """``n`` positions of every joint, the law's joints anywhere in range, a third at a limit."""
    robot = rate.kinematics.robot
    index = robot.indices(rate.joints)
    lower, upper = robot.lower[index], robot.upper[index]
    out = np.tile(start, (n, 1))
    q = rng.uniform(lower, upper, size=(n, len(index)))
    at = rng.uniform(size=q.shape)
    q = np.where(at < 1 / 6, lower, np.where(at > 5 / 6, upper, q))
    out[:, index] = q
    return out


def test_the_policies_keep_every_limit_and_never_drive_a_joint_at_a_limit_further(law):
    rate, start = law
    robot = rate.kinematics.robot
    index = robot.indices(rate.joints)
    lower, upper, vmax = robot.lower[index], robot.upper[index], robot.velocity_limit[index]
    rng = np.random.default_rng(0)
    positions = _random_positions(rate, start, rng, 200)
    velocities = rng.normal(size=(200, 3)) * 10 ** rng.uniform(-3, 1, size=(200, 1))
    for position, v in zip(positions, velocities):
        qdot = rate.joint_velocity(position, v)
        q = position[index]
        assert qdot.shape == (len(rate.joints),)
        assert np.all(np.abs(qdot) <= vmax * (1 + 1e-12))
        assert np.all(qdot[q >= upper] <= 0.0) and np.all(qdot[q <= lower] >= 0.0)
        if rate.limits == "stop":
            after = q + qdot * PERIOD
            assert np.all((after <= upper) | (qdot <= 0.0))
            assert np.all((after >= lower) | (qdot >= 0.0))
        else:
            assert np.all(qdot[q >= upper - rate.limit_margin] <= 0.0)
            assert np.all(qdot[q <= lower + rate.limit_margin] >= 0.0)


def test_a_velocity_command_moves_the_site_along_it_and_holds_its_orientation(law):
    rate, start = law
    kin, robot = rate.kinematics, rate.kinematics.robot
    index = robot.indices(rate.joints)
    position = start.copy()
    kin.set_position(position)
    p0, r0 = kin.site_position(rate.site), kin.site_rotation(rate.site)
    v = np.array([0.02, -0.03, 0.04])
    dt = 0.002
    for _ in range(250):  # 0.5 s, integrated as the sim's servos would
        position[index] += rate.joint_velocity(position, v) * dt
    kin.set_position(position)
    np.testing.assert_allclose(kin.site_position(rate.site) - p0, v * 0.5, atol=1e-3)
    assert np.linalg.norm(rotation_error(r0, kin.site_rotation(rate.site))) < 1e-3


def test_a_turned_site_is_turned_back(law):
    rate, start = law
    kin, robot = rate.kinematics, rate.kinematics.robot
    index = robot.indices(rate.joints)
    position = start.copy()
    position[index[-1]] += 0.1  # the last wrist joint turns the site about its axis
    kin.set_position(position)
    before = np.linalg.norm(rotation_error(rate.orientation, kin.site_rotation(rate.site)))
    for _ in range(500):  # 1 s, no linear velocity wanted
        position[index] += rate.joint_velocity(position, np.zeros(3)) * 0.002
    kin.set_position(position)
    after = np.linalg.norm(rotation_error(rate.orientation, kin.site_rotation(rate.site)))
    assert before > 0.09 and after < 0.2 * before  # k_o = 2 /s: exp(-2) = 0.14 left


def test_bad_arguments_are_refused_naming_the_field():
    with pytest.raises(ValueError, match="limits"):
        ResolvedRate(Kinematics("ur5"), "tool0", UR5.robot.joint_names, np.eye(3),
                     limits="clip")
    rate, q0 = _servo()
    with pytest.raises(ValueError, match="linear_velocity"):
        rate.joint_velocity(q0, [0.0, np.inf, 0.0])
    with pytest.raises(ValueError, match="position"):
        rate.joint_velocity(q0[:5], [0.0, 0.0, 0.0])


def test_the_external_wrench_is_the_force_that_the_efforts_balance():
    rng = np.random.default_rng(3)
    q = np.array([START_JOINTS[j] for j in UR5.robot.joint_names]) + rng.normal(0, 0.2, 6)
    wrench = np.array([5.0, -20.0, 80.0, 1.0, 0.5, -2.0])      # N, N m on the flange
    resting = UR5.external_wrench(q, np.zeros(6))             # -(J^T)^+ (0 - g): gravity alone
    jac = UR5.jacobian(q)
    effort = -jac.T @ (wrench - resting)                      # what holding it takes beyond that
    assert UR5.external_wrench(q, effort) == pytest.approx(wrench, abs=1e-6)
    with pytest.raises(ValueError, match="effort"):
        UR5.external_wrench(q, np.zeros(5))
