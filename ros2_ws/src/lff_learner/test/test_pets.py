"""PETS ([HDM20] Eqs. 11-15): the ensemble learns known dynamics, CEM plans the optimum of a
known model, Eq. 15's terms, the agent refuses bad states; the reference from device
demonstrations (low-pass, PC-GMM + GMR over time, refused bags)."""
import math

import numpy as np
import pytest
import torch

from lff_common.bags import (BagError, DemoInfoData, POSE_STAMPED_TYPE, TRACKED_POSE_TOPIC,
                             BagRecorder, demo_info_message, pose_stamped_message)
from lff_learner.pets import CEMPlanner, CEMSettings, Ensemble, Eq15Reward
from lff_learner.config import PETS
import mujoco

from lff_learner.pets_session import PROTECTIVE_STOP, PegWorld, PetsSettings, peg_state
from lff_learner.reference import (REFERENCES, DeviceDemo, fit_reference, load_device_demos,
                                   lowpass, peg_top)
from lff_sim_bridge.tasks.peg_in_hole import FLANGE_TO_TIP, HOLE_BOTTOM, PEG_LENGTH

torch.set_num_threads(1)


def _linear_data(n=200, seed=0):
    rng = np.random.default_rng(seed)
    s = rng.uniform(-10, 10, (n, 2))
    u = rng.uniform(-1, 1, (n, 2))
    return s, u, s + 0.5 * u


def test_ensemble_learns_known_dynamics():
    s, u, s1 = _linear_data()
    model = Ensemble(2, 2, members=3, hidden=32, seed=0)
    mse = model.fit(s, u, s1, epochs=40, rng=np.random.default_rng(0))
    assert mse < 0.05
    with torch.no_grad():
        pred = model(torch.tensor([[[1.0, 2.0]]]).expand(3, 1, 2),
                     torch.tensor([[[1.0, -1.0]]]).expand(3, 1, 2))
    assert torch.allclose(pred, torch.tensor([1.5, 1.5]), atol=0.15)


def test_cem_plans_towards_the_reward_of_a_known_model():
    s, u, s1 = _linear_data()
    model = Ensemble(2, 2, members=2, hidden=32, seed=1)
    model.fit(s, u, s1, epochs=40, rng=np.random.default_rng(1))
    target = torch.tensor([3.0, -2.0])

    def reward(states, actions, steps):
        return -torch.sum((states - target) ** 2, dim=-1)

    planner = CEMPlanner(model, reward, 1.0, CEMSettings(candidates=100, elites=20), seed=0)
    action = planner.plan(np.zeros(2), 0)
    assert action[0] > 0.5 and action[1] < -0.5       # straight towards the target, bounded
    assert np.all(np.abs(action) <= 1.0)
    with pytest.raises(ValueError, match="state"):
        planner.plan(np.array([np.nan, 0.0]), 0)


def test_eq15_reward_terms():
    reward = Eq15Reward(np.array([[0.0, 0.0, 10.0], [0.0, 0.0, 0.0]]), np.zeros(2), eps=2.0)
    states = np.array([[[3.0, 0.0, 10.0], [1.0, 0.0, 4.0]]])
    actions = np.array([[[0.0, 0.0, 10.0], [0.0, 0.0, 10.0]]])
    r = reward.numpy(states, actions, np.array([0, 1]))
    assert r[0, 0] == pytest.approx(-9.0 - 0.01 * 100.0)   # far from the goal: u_z penalised
    assert r[0, 1] == pytest.approx(-(1.0 + 16.0))          # within eps: not
    assert reward.numpy(states, actions, np.array([5, 9]))[0, 0] == pytest.approx(
        -(9.0 + 100.0) - 1.0)                               # beyond the reference: its last row
    with pytest.raises(ValueError, match="settings|candidates|elites"):
        CEMSettings(candidates=10, elites=20)


def test_eq15_reward_on_a_pose_weighs_both_points():
    reference = np.array([[0.0, 0.0, 0.0, 0.0, 0.0, 50.0]])        # tip, top: upright
    reward = Eq15Reward(reference, np.zeros(2), eps=2.0)
    tilted = np.array([[[0.0, 0.0, 0.0, 3.0, 0.0, 49.9, 7.0, 7.0, 7.0]]])  # flange ignored
    r = reward.numpy(tilted, np.zeros((1, 1, 3)), np.array([0]))
    assert r[0, 0] == pytest.approx(-(9.0 + 0.01), rel=1e-5)


def test_peg_top_and_the_pose_state():
    angle = 0.2                                           # about x: the axis leans to -y
    q = np.array([[math.cos(angle / 2), math.sin(angle / 2), 0.0, 0.0]])
    tip = np.array([[0.5, 0.1, 0.12]])
    top = peg_top(tip, q)[0]
    assert top == pytest.approx(tip[0] + PEG_LENGTH * np.array(
        [0.0, -math.sin(angle), math.cos(angle)]))
    goal = np.asarray(HOLE_BOTTOM)
    flange = goal + (0.0, 0.0, FLANGE_TO_TIP)
    upright = peg_state(goal, np.array([1.0, 0, 0, 0]), flange, "pose")
    assert upright == pytest.approx([0, 0, 0, 0, 0, PEG_LENGTH * 1000, 0, 0, 0], abs=1e-9)
    assert peg_state(goal, q[0], flange, "tip") == pytest.approx(np.zeros(6), abs=1e-9)
    assert PetsSettings(reference="pose").state_dim == 9
    with pytest.raises(ValueError, match="reference"):
        PetsSettings(reference="orientation")
    assert PETS.params["reference"].choices == REFERENCES


def test_lowpass_is_zero_phase():
    t = np.arange(0, 10, 0.2)
    slow = np.sin(2 * np.pi * 0.2 * t)[:, None]
    noisy = slow + 0.2 * np.sin(2 * np.pi * 2.4 * t)[:, None]
    filtered = lowpass(noisy, 5.0)
    assert np.max(np.abs(filtered - slow)[5:-5]) < 0.1     # no lag, the 2.4 Hz term gone
    with pytest.raises(ValueError, match="cutoff"):
        lowpass(noisy, 3.0, cutoff=2.0)


def _demo(kind_success, offset, seed):
    rng = np.random.default_rng(seed)
    t = np.arange(0, 10, 0.2)
    s = np.clip(t / 8.0, 0, 1)
    path = np.column_stack([offset * s, -0.03 * (1 - s), 0.04 * (1 - s)])
    path = path + rng.normal(0, 2e-4, path.shape)
    tilt = 0.2 * np.exp(-((t - 3.0) / 1.5) ** 2) * (1.0 if kind_success else 0.0)
    tops = path + PEG_LENGTH * np.column_stack([np.zeros_like(t), -np.sin(tilt), np.cos(tilt)])
    return DeviceDemo(t, path, tops, kind_success, "", f"d{seed}")


def test_reference_follows_success_components_only():
    demos = [_demo(True, 0.0, 1), _demo(True, 0.0, 2),
             _demo(False, 0.015, 3), _demo(False, -0.015, 4)]
    times = np.arange(0, 10, 0.2)
    ref = fit_reference(demos, times, seed=0, n_sweeps=8)
    assert ref.model.success.any() and (~ref.model.success).any()
    late = times > 7.0
    assert np.all(np.abs(ref.positions[late, 0]) < 0.005)  # not pulled to the overshoots
    with pytest.raises(ValueError, match="successful"):
        fit_reference(demos[2:], times, seed=0)


def test_a_pose_reference_follows_the_successful_tilt():
    demos = [_demo(True, 0.0, 1), _demo(True, 0.0, 2),
             _demo(False, 0.015, 3), _demo(False, -0.015, 4)]
    times = np.arange(0, 10, 0.2)
    ref = fit_reference(demos, times, seed=0, n_sweeps=8, reference="pose")
    assert ref.positions.shape == (times.size, 6)
    lean = ref.positions[:, 4] - ref.positions[:, 1]      # top minus tip in y [m]
    assert lean[np.argmin(np.abs(times - 3.0))] < -0.005  # leaning at 3 s as they did
    assert abs(lean[-1]) < 0.002                          # upright at the end
    with pytest.raises(ValueError, match="reference"):
        fit_reference(demos, times, seed=0, reference="orientation")


def _bag(path, info):
    with BagRecorder(path) as bag:
        bag.add_topic(TRACKED_POSE_TOPIC, POSE_STAMPED_TYPE)
        for k in range(20):
            bag.write_message(TRACKED_POSE_TOPIC, k * 200_000_000 + 1, pose_stamped_message(
                [0.5, 0.1, 0.15 - 0.001 * k], [1, 0, 0, 0], stamp=0.2 * k))
        if info is not None:
            bag.add_topic("/lff/demo_info", "lff_msgs/msg/DemoInfo")
            bag.write_message("/lff/demo_info", 5_000_000_000, demo_info_message(info))
    return str(path)


def test_device_bags_of_the_wrong_robot_or_without_a_label_are_refused(tmp_path):
    label = dict(task="peg_in_hole", joints=("tip_x", "tip_y", "tip_z"), kind="device",
                 labelled=True, success=True)
    good = _bag(tmp_path / "good", DemoInfoData(robot="ur5", **label))
    assert len(load_device_demos([good], task="peg_in_hole", robot="ur5")[0].stamps) == 20
    cases = {"robot 'wam'": DemoInfoData(robot="wam", **label),
             "not labelled": DemoInfoData(robot="ur5", **{**label, "labelled": False,
                                                          "success": False}),
             "no /lff/demo_info": None}
    for reason, info in cases.items():
        path = _bag(tmp_path / reason.replace(" ", "_").replace("'", "").replace("/", ""),
                    info)
        with pytest.raises(BagError, match=reason):
            load_device_demos([path], task="peg_in_hole", robot="ur5")


def _contact_force_on_peg(world):
    model, data = world.sim.model, world.sim.data
    peg = model.geom("wrist/peg").id
    total, f6 = np.zeros(3), np.zeros(6)
    for k in range(data.ncon):
        contact = data.contact[k]
        if peg in (contact.geom1, contact.geom2):
            mujoco.mj_contactForce(model, data, k, f6)
            sign = 1.0 if contact.geom2 == peg else -1.0
            total += sign * contact.frame.reshape(3, 3).T @ f6[:3]
    return total


def test_pressing_the_peg_onto_the_block_ends_in_the_protective_stop():
    world = PegWorld(PetsSettings(force_limit=150.0))
    world.reset()
    pressed = []
    for _ in range(15):                                   # 3 s straight down at 20 mm/s
        world.step(np.array([0.0, 0.0, -20.0]))
        joints = world.sim.joint_state()
        true = _contact_force_on_peg(world)
        if np.linalg.norm(true) > 20.0:
            estimate = world.force_limit.force(joints.position, joints.effort)
            pressed.append((np.linalg.norm(estimate), np.linalg.norm(true)))
        if world.ended:
            break
    assert world.stop.startswith("protective stop") and world.sim.outcome() is None
    estimate, true = np.array(pressed).T
    assert np.all(np.abs(estimate - true) <= 0.1 * true + 2.0)   # the robot's own estimate
    assert 150.0 < estimate[-1] < 300.0                    # stopped as the limit was passed
    assert PROTECTIVE_STOP == "protective_stop"
