"""The shipped demonstration bags (bags/, written by tools/make_bags.py): they read with both
bag readers, carry their labels, hold what the README promises (the WAM training sets: per
scripted person one failure of each kind; the refined NAO throws labelled by the robot's
execution; the peg-in-hole device takes; the grasp demonstrations' split; the six players'
attempts at every parameter-space platform), and the learner fits from them, in the library and
through the learner node's ~/fit.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from lff_learner.dataset import build_dataset
from lff_learner.demos import load_trajectories
from lff_learner.model import fit_model
from lff_msgs.srv import FitModel
from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.task import get_task
from lff_common.bags import read_attempts_bag, read_bag, read_demo_bag
from lff_common.bags.sets import training_set, training_sets
from lff_sim_bridge.platforms import get_platform
from lff_teach.people import people
from lff_teach.players import PLAYERS
from lff_teach.synthetic_skeleton import N_ACTORS, N_REPETITIONS, sparse_throws

BAGS = Path(__file__).resolve().parents[1] / "bags"
WAM_TASKS = ("flipup", "basket")
SKELETON_SEED = 0  # tools/make_bags.py
MAX_SIZE = 30e6    # [bytes] 13 people's 26 WAM takes (every joint at 500 Hz), 34 throws, the
                   # 15 peg-in-hole device takes and the 240 grasp demonstrations (7.8 MB)
FIT = dict(k_range=range(1, 5), n_init=2, random_state=3)


def bags_of(task: str) -> list[Path]:
    return sorted(p.parent for p in (BAGS / task).rglob("metadata.yaml"))


ALL_BAGS = [bag for task in (*WAM_TASKS, "nao_basket") for bag in bags_of(task)]


def mcap_messages(bag: Path) -> dict[str, list]:
    """Every message decoded by mcap + mcap_ros2 (independent of rosbags): topic -> messages."""
    (path,) = bag.glob("*.mcap")
    out: dict[str, list] = {}
    with path.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, channel, _, decoded in reader.iter_decoded_messages(log_time_order=True):
            out.setdefault(channel.topic, []).append(decoded)
    return out


def test_bags_are_shipped_and_stay_small():
    assert ALL_BAGS, f"no bags under {BAGS}: run tools/make_bags.py"
    total = sum(p.stat().st_size for p in BAGS.rglob("*") if p.is_file())
    assert total < MAX_SIZE, f"bags/ holds {total / 1e6:.1f} MB"


@pytest.mark.parametrize("bag", ALL_BAGS, ids=lambda p: str(p.relative_to(BAGS)))
def test_every_bag_reads_with_both_readers_and_carries_its_label(bag):
    task = get_task(bag.relative_to(BAGS).parts[0])
    demo = read_demo_bag(bag)
    ours = read_bag(bag).messages
    theirs = mcap_messages(bag)
    assert {t: len(m) for t, m in ours.items() if m} == {t: len(m) for t, m in theirs.items()}
    for (_, mine), other in zip(ours["/joint_states"], theirs["/joint_states"]):
        assert list(mine.name) == list(other.name)
        np.testing.assert_array_equal(mine.position, other.position)
    (label,) = theirs["/lff/demo_info"]
    info = demo.info
    assert info.labelled and label.labelled
    assert (label.success, label.failure_mode) == (info.success, info.failure_mode)
    assert (info.task, info.robot, info.joints) == (task.name, task.robot, (task.joint,))
    assert 0.0 <= info.reward <= 1.0
    assert info.success == (info.failure_mode == "")
    assert info.success or info.failure_mode in task.failure_modes


@pytest.mark.parametrize("task_name", WAM_TASKS)
def test_each_person_of_a_wam_task_failed_once_of_each_kind(task_name):
    task = get_task(task_name)
    sets = training_sets(BAGS, task_name)
    assert list(sets) == [p.name for p in people(task_name)]      # 10 FlipUp, 3 Basket people
    for name, bags in sets.items():
        assert sorted(b.name for b in bags) == sorted(task.failure_modes)
        for bag in bags:
            demo = read_demo_bag(bag)
            assert (demo.info.success, demo.info.failure_mode) == (False, bag.name)
            assert demo.info.kind == "kinesthetic"
            assert demo.info.demonstrator == f"{name} (scripted hand)"
            # the arm as the sim reports it: every joint, every control period, from the start
            assert tuple(demo.joint_states.names) == Simulation(task.robot, task).joint_names
            np.testing.assert_allclose(np.diff(demo.joint_states.stamps), 0.002, atol=1e-9)
            stamps, positions = demo.select([task.joint])
            assert positions[0, 0] == pytest.approx(task.start_position, abs=1e-9)
            moved = positions[-1, 0] - positions[0, 0]
            assert np.sign(moved) == np.sign(task.end_position - task.start_position)
            assert abs(moved) > 0.8 * abs(task.end_position - task.start_position)


def test_the_people_differ():
    """Distinct profiles: the sets are not one person's takes again (peak speeds of the
    too-fast failures spread over more than 10 %)."""
    task = get_task("flipup")
    peaks = []
    for bags in training_sets(BAGS, "flipup").values():
        _, positions = read_demo_bag(bags[-1]).select([task.joint])
        peaks.append(np.abs(np.diff(positions[:, 0])).max() / 0.002)
    assert max(peaks) / min(peaks) > 1.1


def test_the_nao_throws_are_the_usable_ones_labelled_by_their_execution():
    task = get_task("nao_basket")
    bags = bags_of("nao_basket")
    expected = {f"actor{a + 1:02d}_rep{r + 1}" for a in range(N_ACTORS)
                for r in range(N_REPETITIONS)} - {
        f"actor{a + 1:02d}_rep{r + 1}" for a, r in sparse_throws(seed=SKELETON_SEED)}
    assert {b.name for b in bags} == expected  # 36 less the two too sparse to refine
    sim = Simulation(task.robot, task)
    verdicts = []
    for bag in bags:
        demo = read_demo_bag(bag)
        assert demo.info.kind == "skeleton" and demo.info.robot == "nao"
        assert len(demo.skeleton) > 0  # the raw frames are kept
        stamps, positions = demo.select([task.joint])
        np.testing.assert_allclose(np.diff(stamps), 1 / 30, atol=1e-6)
        assert (positions.min(), positions.max()) == pytest.approx(
            (task.start_position, task.end_position))
        # execute it again here: positions interpolated at the control period, differenced
        grid = np.arange(stamps[0], stamps[-1] + sim.control_period, sim.control_period)
        path = np.interp(np.minimum(grid, stamps[-1]), stamps, positions[:, 0])
        sim.reset(initial_position=[path[0]])
        for command in np.diff(path) / sim.control_period:
            sim.step([command])
        while sim.outcome() is None:
            sim.step([0.0])
        outcome = sim.outcome()
        assert (outcome.success, outcome.failure_mode) == (demo.info.success,
                                                           demo.info.failure_mode), bag.name
        assert math.isclose(outcome.reward, demo.info.reward, rel_tol=0.05), bag.name
        verdicts.append(outcome.success)
    assert 0 < sum(verdicts) < len(verdicts)  # some throws get the ball in, most do not


@pytest.mark.parametrize("task_name, methods", [("flipup", ("dmm", "balanced", "mean")),
                                                ("basket", ("dmm", "balanced", "mean")),
                                                ("nao_basket", ("dmm", "mean"))])
def test_the_learner_library_fits_each_tasks_bags(task_name, methods):
    task = get_task(task_name)
    demos, joints = load_trajectories(training_set(BAGS, task_name))   # one set
    assert joints == (task.joint,)
    dataset = build_dataset(demos)
    towards_the_end = np.sign(task.end_position - task.start_position)
    for method in methods:
        model = fit_model(dataset, joints, method, **FIT)
        assert model.n_components >= 1 and model.n_points == len(dataset.X)
        # just after the start, every learned field moves on towards the task's end
        state = np.array([task.start_position + 0.1 * (task.end_position - task.start_position)])
        velocity, info = model.policy(0).velocity(state)
        assert np.isfinite(velocity).all() and np.sign(velocity[0]) == towards_the_end
        assert 0.0 <= info.exploration <= 1.0


def test_the_learner_node_fits_from_the_shipped_bags(ros, launch, tmp_path):
    launch.run("lff_learner", "learner", name="learner_shipped", wait_node="learner_shipped",
               remaps={"__node": "learner_shipped"},
               params={"k_min": 1, "k_max": 4, "restarts": 2, "seed": 3,
                       "model_dir": str(tmp_path / "models")})
    fit = ros.client(FitModel, "/learner_shipped/fit")
    for task_name, method in (("flipup", "balanced"), ("basket", "dmm")):
        bags = [str(b) for b in training_set(BAGS, task_name)]
        reply = ros.call(fit, FitModel.Request(bag_paths=bags, method=method, seed=3))
        assert reply.ok, reply.message
        status = reply.status
        assert status.fitted and status.method == method
        assert list(status.joints) == [get_task(task_name).joint]
        assert list(status.merged_bags) == bags and status.n_components >= 1


def test_the_peg_in_hole_device_demonstrations_are_those_of_hdm20():
    """[HDM20] Sect. IV-A: 15 demonstrations of 10 s at 5 Hz, 3 successful and 12 failed (three
    overshoots in each of four directions), labelled by the task monitor."""
    from lff_common.bags import read_pose_bag

    bags = bags_of("peg_in_hole")
    assert len(bags) == 15
    infos = [read_pose_bag(b) for b in bags]
    assert sum(i.info.success for i in infos) == 3
    modes = sorted(i.info.failure_mode for i in infos if not i.info.success)
    assert modes == sorted([f"overshoot_{d}" for d in ("+x", "-x", "+y", "-y")] * 3)
    for bag in infos:
        assert bag.info.kind == "device" and bag.info.robot == "ur5"
        assert len(bag.stamps) == 51 and np.allclose(np.diff(bag.stamps), 0.2)


@pytest.mark.parametrize("obj, split", [("cuboid", (87, 33)), ("mug", (76, 44))])
def test_the_grasp_demonstrations_have_the_papers_split(obj, split):
    from lff_learner.irl.demos import load_grasp_demos

    demos = load_grasp_demos(BAGS / "grasp" / obj, obj)
    assert (sum(d.success for d in demos), sum(not d.success for d in demos)) == split
    assert all(len(d) <= 100 for d in demos)
    assert {d.failure_mode for d in demos if not d.success} <= {"collision", "tipped", "missed",
                                                                  "slipped", "timeout"}


PLAYER_PLATFORMS = ("golf_wavy", "golf_arctan", "golf_wavy_2d", "golf_arctan_2d", "abstract_4d")


@pytest.mark.parametrize("platform_name", PLAYER_PLATFORMS)
def test_each_platform_has_the_six_players_who_tried_until_they_succeeded(platform_name):
    platform = get_platform(platform_name)
    bags = bags_of(platform_name)
    assert [b.name for b in bags] == sorted(f"player_{p.name}" for p in PLAYERS)
    for bag in bags:
        attempts = read_attempts_bag(bag)
        assert attempts.info.kind == "attempts" and attempts.info.success
        assert attempts.info.demonstrator == bag.name.removeprefix("player_")
        assert attempts.info.joints == platform.space.names
        outcomes = [a.outcome for a in attempts.attempts]
        assert len(outcomes) >= 3 and outcomes[-1].success   # tools/make_bags.py MIN_ATTEMPTS
        assert not any(o.success for o in outcomes[:-1])
        theta = np.array([a.parameters.values for a in attempts.attempts])
        assert np.all(platform.space.contains(theta))
    first = read_attempts_bag(bags[0]).attempts
    assert {t: len(m) for t, m in mcap_messages(bags[0]).items()} == {
        "/lff/trial_parameters": len(first), "/lff/trial_outcome": len(first),
        "/lff/demo_info": 1}
    # a player's attempts are what the platform gives for their theta: replay a first and a
    # last one. The labels match exactly; the reward to 5 %, as MuJoCo's arithmetic differs in
    # the last bits between CPUs and a rolling ball carries that to where it stops (golf rewards
    # replayed on two machines of ours differed by up to 1.8 %, no label changed).
    for attempt in (first[0], first[-1]):
        o = platform.attempt(attempt.parameters.values).outcome
        assert (o.success, o.failure_mode) == (attempt.outcome.success,
                                               attempt.outcome.failure_mode)
        assert o.reward == pytest.approx(attempt.outcome.reward, rel=0.05)
