"""The model files against docs/robots.md.

The reference values below are typed in by hand from robots.md (never read back from the
models): JOINTS[robot] = (ROS joint name, lower [rad], upper [rad], velocity [rad/s], effort
[N m]) in the order the robot reports its joints; MASSES[robot]: body name -> link mass [kg].
"""
import math

import mujoco
import numpy as np
import pytest

from lff_sim_bridge.assets import model_path
from lff_sim_bridge.robot import ROBOT_NAMES, load_robot

PI = math.pi

_WAM = [
    ("wam/base_yaw_joint", -2.6, 2.6, 2.0, 60.0),
    ("wam/shoulder_pitch_joint", -1.985, 1.985, 2.0, 60.0),
    ("wam/shoulder_yaw_joint", -2.8, 2.8, 2.0, 45.0),
    ("wam/elbow_pitch_joint", -0.9, PI, 2.0, 30.0),
    ("wam/wrist_yaw_joint", -4.55, 1.25, 2.0, 10.0),
    ("wam/wrist_pitch_joint", -1.5707, 1.5707, 2.0, 10.0),
    ("wam/palm_yaw_joint", -3.0, 3.0, 2.0, 10.0),
]

_UR5 = [
    ("shoulder_pan_joint", -2 * PI, 2 * PI, PI, 150.0),
    ("shoulder_lift_joint", -2 * PI, 2 * PI, PI, 150.0),
    ("elbow_joint", -PI, PI, PI, 150.0),
    ("wrist_1_joint", -2 * PI, 2 * PI, PI, 28.0),
    ("wrist_2_joint", -2 * PI, 2 * PI, PI, 28.0),
    ("wrist_3_joint", -2 * PI, 2 * PI, PI, 28.0),
]


def _baxter_arm(side):
    """An arm's 7 joints, then its gripper's two fingers (slide joints: m, m/s, N)."""
    return [
        (f"{side}_s0", -1.70168, 1.70168, 1.5, 50.0),
        (f"{side}_s1", -2.147, 1.047, 1.5, 50.0),
        (f"{side}_e0", -3.05418, 3.05418, 1.5, 50.0),
        (f"{side}_e1", -0.05, 2.618, 1.5, 50.0),
        (f"{side}_w0", -3.059, 3.059, 4.0, 15.0),
        (f"{side}_w1", -1.5708, 2.094, 4.0, 15.0),
        (f"{side}_w2", -3.059, 3.059, 4.0, 15.0),
        (f"{side[0]}_gripper_l_finger_joint", 0.0, 0.04, 0.1, 20.0),
        (f"{side[0]}_gripper_r_finger_joint", -0.04, 0.0, 0.1, 20.0),
    ]


# robots.md gives no velocity or effort for head_pan; the model's 1.0 rad/s and 10 N m are
# its own choice (README.md says so).
_BAXTER = [("head_pan", -1.3963, 1.3963, 1.0, 10.0)] + _baxter_arm("left") + _baxter_arm("right")

_NAO = [
    ("HeadYaw", -2.08567, 2.08567, 8.27, 1.547),
    ("HeadPitch", -0.671952, 0.514872, 7.19, 1.532),
    ("LHipYawPitch", -1.14529, 0.740718, 4.16, 3.348),
    ("LHipRoll", -0.379435, 0.79046, 4.16, 3.348),
    ("LHipPitch", -1.53589, 0.48398, 6.40, 3.023),
    ("LKneePitch", -0.0923279, 2.11255, 6.40, 3.023),
    ("LAnklePitch", -1.18944, 0.922581, 6.40, 3.023),
    ("LAnkleRoll", -0.397761, 0.768992, 4.16, 3.348),
    ("RHipYawPitch", -1.14529, 0.740718, 4.16, 3.348),
    ("RHipRoll", -0.79046, 0.379435, 4.16, 3.348),
    ("RHipPitch", -1.53589, 0.48398, 6.40, 3.023),
    ("RKneePitch", -0.0923279, 2.11255, 6.40, 3.023),
    ("RAnklePitch", -1.1863, 0.932006, 6.40, 3.023),
    ("RAnkleRoll", -0.768992, 0.397761, 4.16, 3.348),
    ("LShoulderPitch", -2.08567, 2.08567, 8.27, 1.329),
    ("LShoulderRoll", -0.314159, 1.32645, 7.19, 1.7835),
    ("LElbowYaw", -2.08567, 2.08567, 8.27, 1.547),
    ("LElbowRoll", -1.54462, -0.0349066, 7.19, 1.532),
    ("LWristYaw", -1.82387, 1.82387, 24.6, 0.4075),
    ("LHand", 0.0, 1.0, 8.33, 0.292),
    ("RShoulderPitch", -2.08567, 2.08567, 8.27, 1.329),
    ("RShoulderRoll", -1.32645, 0.314159, 7.19, 1.7835),
    ("RElbowYaw", -2.08567, 2.08567, 8.27, 1.547),
    ("RElbowRoll", 0.0349066, 1.54462, 7.19, 1.532),
    ("RWristYaw", -1.82387, 1.82387, 24.6, 0.4075),
    ("RHand", 0.0, 1.0, 8.33, 0.292),
]

# The putter is this project's own (no real robot): its values are those docs/robots.md lists
# for it.
_PUTTER = [
    ("putter/aim_joint", -1.2, 1.2, 1.0, 10.0),
    ("putter/swing_joint", -0.9, 0.9, 5.0, 20.0),
]

JOINTS = {"wam": _WAM, "ur5": _UR5, "baxter": _BAXTER, "nao": _NAO, "putter": _PUTTER}

# Joints that follow another and have no servo of their own (follower -> leader).
MIMIC = {"wam": {}, "ur5": {}, "baxter": {}, "nao": {"RHipYawPitch": "LHipYawPitch"},
         "putter": {}}

_BAXTER_LINKS = ("upper_shoulder", "lower_shoulder", "upper_elbow", "lower_elbow",
                 "upper_forearm", "lower_forearm", "wrist", "hand")
_BAXTER_LINK_MASSES = (5.700, 3.227, 4.313, 2.072, 2.247, 1.610, 0.351, 0.191)
_NAO_LEG = ("Pelvis", "Hip", "Thigh", "Tibia", "AnklePitch")
_NAO_LEG_MASSES = (0.0698, 0.1305, 0.3897, 0.2914, 0.1342)
_NAO_ARM = ("Shoulder", "Bicep", "Elbow", "ForeArm")
_NAO_ARM_MASSES = (0.0750, 0.1578, 0.0648, 0.0776)

MASSES = {
    "wam": dict(zip(("wam/shoulder_yaw_link", "wam/shoulder_pitch_link", "wam/upper_arm_link",
                     "wam/forearm_link", "wam/wrist_yaw_link", "wam/wrist_pitch_link",
                     "wam/wrist_palm_link"),
                    (10.768, 3.875, 1.802, 2.400, 0.124, 0.418, 0.069))),
    "ur5": dict(zip(("shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link",
                     "wrist_2_link", "wrist_3_link"),
                    (3.7, 8.393, 2.275, 1.219, 1.219, 0.1879))),
    "baxter": {"head": 0.548,
               **{f"{side}_{link}": mass for side in ("left", "right")
                  for link, mass in zip(_BAXTER_LINKS, _BAXTER_LINK_MASSES)}},
    "nao": {"torso": 1.0496, "Neck": 0.0644, "Head": 0.6053,
            **{f"{s}{link}": mass for s in "LR" for link, mass in zip(_NAO_LEG, _NAO_LEG_MASSES)},
            "l_ankle": 0.1618, "r_ankle": 0.1618,
            **{f"{s}{link}": mass for s in "LR" for link, mass in zip(_NAO_ARM, _NAO_ARM_MASSES)}},
    "putter": {"putter/aim_link": 0.55, "putter/swing_link": 0.45},
}

# NAO's wrist link (0.1853 kg in robots.md) is split into the wrist body and the finger body of
# the Hand joint: the test compares their sum.
SPLIT_MASSES = {"nao": {("l_wrist", "l_gripper"): 0.1853, ("r_wrist", "r_gripper"): 0.1853}}

TOTAL_MASS = {"nao": 5.195}

TOL = 1e-6  # the files type pi as 3.1415927


def _compiled(robot):
    return mujoco.MjModel.from_xml_path(str(model_path(f"{robot}.xml")))


@pytest.mark.parametrize("robot", ROBOT_NAMES)
def test_joint_names_and_count_are_the_ros_names(robot):
    expected = [row[0] for row in JOINTS[robot]]
    loaded = load_robot(robot)
    assert list(loaded.joint_names) == expected
    assert dict(loaded.mimic) == MIMIC[robot]
    assert list(loaded.actuated_joints) == [j for j in expected if j not in MIMIC[robot]]
    model = _compiled(robot)
    assert model.nu == len(expected) - len(MIMIC[robot])
    assert [model.actuator(a).name for a in range(model.nu)] == list(loaded.actuated_joints)


def test_joint_counts_match_the_issue():
    # wam 7, ur5 6, baxter 14 arm joints + head_pan + 2 x 2 gripper fingers, nao 26 reported
    # joints with 25 DOF; the golf putter 2 (aim, swing).
    counts = {r: (len(load_robot(r).joint_names), len(load_robot(r).actuated_joints))
              for r in ROBOT_NAMES}
    assert counts == {"wam": (7, 7), "ur5": (6, 6), "baxter": (19, 19), "nao": (26, 25),
                      "putter": (2, 2)}


@pytest.mark.parametrize("robot", ROBOT_NAMES)
def test_limits_in_the_mjcf_equal_robots_md(robot):
    model = _compiled(robot)
    for name, lower, upper, velocity, effort in JOINTS[robot]:
        j = model.joint(name).id
        np.testing.assert_allclose(model.jnt_range[j], [lower, upper], atol=TOL, err_msg=name)
        np.testing.assert_allclose(model.jnt_actfrcrange[j], [-effort, effort], atol=TOL,
                                   err_msg=name)
        if name in MIMIC[robot]:
            continue
        a = model.actuator(name).id
        assert model.actuator_trnid[a, 0] == j
        np.testing.assert_allclose(model.actuator_ctrlrange[a], [-velocity, velocity], atol=TOL,
                                   err_msg=name)
        np.testing.assert_allclose(model.actuator_forcerange[a], [-effort, effort], atol=TOL,
                                   err_msg=name)


@pytest.mark.parametrize("robot", ROBOT_NAMES)
def test_robot_api_reports_robots_md_limits(robot):
    loaded = load_robot(robot)
    rows = np.array([row[1:] for row in JOINTS[robot]])
    np.testing.assert_allclose(loaded.lower, rows[:, 0], atol=TOL)
    np.testing.assert_allclose(loaded.upper, rows[:, 1], atol=TOL)
    np.testing.assert_allclose(loaded.velocity_limit, rows[:, 2], atol=TOL)
    np.testing.assert_allclose(loaded.effort_limit, rows[:, 3], atol=TOL)


@pytest.mark.parametrize("robot", ROBOT_NAMES)
def test_link_masses_equal_robots_md(robot):
    model = _compiled(robot)
    for body, mass in MASSES[robot].items():
        assert model.body(body).mass[0] == pytest.approx(mass, abs=1e-9), body
    for bodies, mass in SPLIT_MASSES.get(robot, {}).items():
        assert sum(model.body(b).mass[0] for b in bodies) == pytest.approx(mass, abs=1e-9)
    if robot in TOTAL_MASS:
        assert mujoco.mj_getTotalmass(model) == pytest.approx(TOTAL_MASS[robot], abs=1e-3)


@pytest.mark.parametrize("robot", ROBOT_NAMES)
def test_every_moving_link_is_gravity_compensated_by_its_motors(robot):
    model = _compiled(robot)
    moving = [b for b in range(1, model.nbody) if model.body_weldid[b] != 0]
    assert moving and all(model.body_gravcomp[b] == 1.0 for b in moving)
    assert all(model.jnt_actgravcomp)


@pytest.mark.parametrize("robot", ROBOT_NAMES)
def test_home_pose_is_within_limits_and_free_of_contacts(robot):
    model = _compiled(robot)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    assert data.ncon == 0, [(model.geom(c.geom1).name, model.geom(c.geom2).name)
                            for c in data.contact]
    loaded = load_robot(robot)
    assert np.all((loaded.lower <= loaded.home) & (loaded.home <= loaded.upper))
    np.testing.assert_array_equal(loaded.home, data.qpos[model.jnt_qposadr])


def test_non_adjacent_links_collide():
    # Folding the WAM's elbow fully (pi) with the wrist pitched back drives the palm into the
    # upper arm: a self-collision the model must report, not pass through.
    model = _compiled("wam")
    data = mujoco.MjData(model)
    data.qpos[:] = [0, 0, 0, np.pi, 0, 1.5, 0]
    mujoco.mj_forward(model, data)
    bodies = {frozenset((model.body(model.geom_bodyid[c.geom1]).name,
                         model.body(model.geom_bodyid[c.geom2]).name)) for c in data.contact}
    assert bodies and all(len(pair) == 2 for pair in bodies)
    for pair in bodies:
        a, b = sorted(model.body(name).id for name in pair)
        assert model.body_parentid[b] != a, f"adjacent links {pair} in contact"


def test_nao_right_hip_yaw_pitch_mimics_the_left():
    model = _compiled("nao")
    eq = model.equality("RHipYawPitch_mimic")
    assert model.eq_type[eq.id] == mujoco.mjtEq.mjEQ_JOINT
    assert model.joint(model.eq_obj1id[eq.id]).name == "RHipYawPitch"
    assert model.joint(model.eq_obj2id[eq.id]).name == "LHipYawPitch"
    np.testing.assert_array_equal(model.eq_data[eq.id, :5], [0, 1, 0, 0, 0])


def test_unknown_robot_is_a_value_error_naming_the_choices():
    with pytest.raises(ValueError, match="robot: unknown robot 'pr2'.*wam, ur5, baxter, nao"):
        load_robot("pr2")


def test_baxter_gripper_fingers_are_slide_joints_in_metres():
    baxter = load_robot("baxter")
    fingers = tuple(f"{s}_gripper_{f}_finger_joint" for s in "lr" for f in "lr")
    assert baxter.prismatic == fingers
    assert baxter.unit("r_gripper_l_finger_joint") == "m" and baxter.unit("right_s0") == "rad"
    with pytest.raises(ValueError, match=r"r_gripper_l_finger_joint = 0.05 m is outside its "
                                         r"range \[0.0, 0.04\] m"):
        baxter.check_position(["r_gripper_l_finger_joint"], [0.05])
    # home: both grippers open, the inner faces of the finger pads 100 mm apart
    model = _compiled("baxter")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_forward(model, data)
    for side in ("left", "right"):
        gap = np.linalg.norm(data.site(f"{side}_gripper_l_tip").xpos
                             - data.site(f"{side}_gripper_r_tip").xpos)
        assert gap == pytest.approx(0.10, abs=1e-9)


def test_robot_checks_positions_against_its_limits():
    wam = load_robot("wam")
    with pytest.raises(ValueError, match=r"wam/elbow_pitch_joint = 3.5 rad is outside its "
                                         r"range \[-0.9, 3.14159"):
        wam.check_position(["wam/base_yaw_joint", "wam/elbow_pitch_joint"], [0.0, 3.5])
    with pytest.raises(ValueError, match="expected 2 values"):
        wam.check_position(["wam/base_yaw_joint", "wam/elbow_pitch_joint"], [0.0])
    with pytest.raises(ValueError, match="'elbow' is not a joint of wam"):
        wam.index("elbow")
