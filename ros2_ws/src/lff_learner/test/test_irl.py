"""The IRL of [XLZ19]: halfspace potential, Eq. 15's hulls, metrics, grasp bags, a short fit."""
from __future__ import annotations

import copy
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch

from lff_common.bags import JointStates, read_bag, rewrite_demo_info, write_demo_bag
from lff_learner.irl.agent import Agent, AgentConfig, ReplayBuffer, SavedPolicy
from lff_learner.irl.birlf import PolicyWalk
from lff_learner.irl.context import Rollout, TrainingContext, discount_weights, discounted_counts
from lff_learner.irl.demos import GraspBagError, GraspDemo, load_grasp_demos, read_grasp_bag
from lff_learner.irl.gpirl import GpIrl
from lff_learner.irl.ground_truth import DEMO_REWARD, OTHER_REWARD, SUCCESS_REWARD, HullReward
from lff_learner.irl.halfspace import normals, potential, set_similarity
from lff_learner.irl.metrics import Scorer, average_value_difference, relative_reward_mse
from lff_learner.irl.training import TrainConfig, train
from lff_learner.irl.yardsticks import GroundTruthReward

SHIPPED = Path(__file__).resolve().parents[4] / "bags" / "grasp" / "cuboid"


def _greedy_by_sorting(a, b):
    score = (1.0 + a @ b.T) / 2.0
    used_r, used_c, taken = set(), set(), []
    for flat in np.argsort(-score, axis=None, kind="stable"):
        i, j = divmod(int(flat), score.shape[1])
        if i in used_r or j in used_c:
            continue
        used_r.add(i), used_c.add(j)
        taken.append(score[i, j])
    return float(np.mean(taken))


@pytest.mark.parametrize("n, m", [(7, 7), (30, 12), (5, 40)])
def test_set_similarity_is_the_greedy_best_pair_matching(n, m):
    rng = np.random.default_rng(n * m)
    a = rng.normal(size=(n, 5))
    b = rng.normal(size=(m, 5))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    assert set_similarity(a, b) == pytest.approx(_greedy_by_sorting(a, b), abs=1e-12)
    assert set_similarity(a, a) == pytest.approx(1.0)


def test_potential_rewards_a_policy_that_acts_like_the_successes():
    rng = np.random.default_rng(0)
    k, n, m = 4, 20, 3
    alt = rng.normal(size=(n, m, k))
    good, bad = rng.normal(size=(n, k)) + 3.0, rng.normal(size=(n, k)) - 3.0
    # a policy equal to D's actions and opposite to F's: dU near its maximum
    du = potential((good, good, alt), (bad, good, alt))
    assert du > 0.3
    assert potential((bad, good, alt), (good, good, alt)) == pytest.approx(-du)
    unit = normals(good, alt)
    np.testing.assert_allclose(np.linalg.norm(unit, axis=1), 1.0)


def test_birlf_a_anneals_beta2_to_beta1_in_steps_of_50_episodes():
    walk = PolicyWalk("birlf_a", 4, np.random.default_rng(0), beta1=100.0, beta2=1000.0)
    values = [walk.beta2_at(e, 600) for e in (0, 49, 50, 300, 550, 599)]
    assert values[0] == values[1] == 1000.0
    assert 100.0 < values[2] < 1000.0 and values[-1] == values[-2] == 100.0
    assert np.linalg.norm(walk.omega) == pytest.approx(1.0)


def test_eq15_hulls_and_the_metrics():
    rng = np.random.default_rng(1)
    # states varying in 2 of 9 dimensions, as the grasp states vary in a few
    basis = np.linalg.qr(rng.normal(size=(9, 2)))[0].T
    demos = []
    for _ in range(6):
        path = np.linspace([0.0, 0.0], [1.0, 1.0], 8) + rng.normal(0, 0.05, (8, 2))
        path[-1] = [1.0, 1.0] + rng.normal(0, 0.05, 2)
        demos.append(path @ basis)
    reward = HullReward(demos)
    inside_final = np.mean([d[-1] for d in demos], axis=0)
    inside_path = np.array([0.5, 0.5]) @ basis
    off_plane = inside_path + 0.1 * np.linalg.svd(basis)[2][-1]
    np.testing.assert_allclose(reward(np.array([inside_final, inside_path, off_plane])),
                               [SUCCESS_REWARD, DEMO_REWARD, OTHER_REWARD])
    own = demos[0]
    assert relative_reward_mse(reward, [own], own, reward.span) == 0.0
    far = np.full((3, 9), 5.0)
    assert relative_reward_mse(reward, [own], far, reward.span) > 0.0
    assert average_value_difference(reward, [own], own) == 0.0
    assert average_value_difference(reward, [own], far) > 0.0


def test_the_scorer_gives_both_metrics_with_the_demonstrations_rewards_computed_once():
    rng = np.random.default_rng(2)
    demos = [np.cumsum(rng.normal(0, 0.1, (n, 9)), axis=0) for n in (12, 9, 15)]
    reward = HullReward(demos)
    calls = []
    scorer = Scorer(lambda s: calls.append(len(s)) or reward(s), demos, reward.span)
    for trajectory in (demos[0], demos[1][:5], demos[2] + 0.5):
        assert scorer(trajectory) == {
            "avd": average_value_difference(reward, demos, trajectory),
            "mse": relative_reward_mse(reward, demos, trajectory, reward.span)}
    assert len(calls) == len(demos) + 3  # each demonstration once, then one per trajectory


def test_the_mu_table_is_mu_of_the_pairs_the_policy_and_the_alternatives():
    rng = np.random.default_rng(3)
    states = rng.normal(size=(40, 9))
    agent = Agent(states.mean(axis=0), states.std(axis=0), seed=1)
    actions = rng.uniform(-1.0, 1.0, (40, 4))
    alternatives = rng.uniform(-1.0, 1.0, (40, 3, 4))
    taken, policy, other = agent.mu_table(states, actions, alternatives)
    np.testing.assert_allclose(taken, agent.mu(states, actions).numpy(), atol=1e-6)
    np.testing.assert_allclose(policy, agent.mu(states, agent.policy_actions(states)).numpy(),
                               atol=1e-6)
    np.testing.assert_allclose(other, agent.mu(np.repeat(states, 3, axis=0),
                                               alternatives.reshape(-1, 4)).numpy()
                               .reshape(40, 3, -1), atol=1e-6)


def test_the_gp_reward_follows_its_parameters_after_each_step():
    rng = np.random.default_rng(4)
    demos = [GraspDemo(np.cumsum(rng.normal(0, 0.01, (11, 9)), axis=0),
                       rng.uniform(-1, 1, (10, 4)), True) for _ in range(4)]
    states = np.concatenate([d.states for d in demos])
    gp = GpIrl(states, states.mean(axis=0), states.std(axis=0), 0.95, rng, inducing=6,
               iterations=3)
    before = gp.reward_features(states)
    ctx = TrainingContext(None, None, demos, [], rng, 2,
                          recent=[Rollout(states[:7] + 0.02, True)])
    gp.step(0, ctx)
    after = gp.reward_features(states)
    assert not torch.equal(before, after)
    with torch.no_grad():  # what the updated parameters give, computed afresh
        l, beta = torch.exp(gp.log_l), torch.exp(gp.log_beta)
        z = (torch.as_tensor(states, dtype=torch.float32) - gp._m) / gp._s
        k = lambda a, b: beta * torch.exp(-0.5 * torch.cdist(a / l, b / l) ** 2)
        kzz = k(gp.z, gp.z) + 1e-4 * torch.eye(len(gp.z))
        expected = k(z, gp.z) @ torch.linalg.solve(kzz, gp.u)
    torch.testing.assert_close(after[:, 0], expected, rtol=1e-4, atol=1e-5)


@pytest.fixture(scope="module")
def grasp_bags(tmp_path_factory):
    """Four successful shipped cuboid bags (tools/make_bags.py) and two failed ones, the first
    of them missed (the gripper shut on nothing), copied."""
    out = tmp_path_factory.mktemp("bags") / "cuboid"
    out.mkdir()
    successes, missed, other = [], [], []
    for bag in sorted(p.parent for p in SHIPPED.glob("*/metadata.yaml")):
        info = read_bag(bag, topics=["/lff/demo_info"]).messages["/lff/demo_info"][-1][1]
        kind = successes if info.success else missed if info.failure_mode == "missed" else other
        kind.append(bag)
    for bag in successes[:4] + missed[:1] + other[:1]:
        shutil.copytree(bag, out / bag.name)
    return out


def test_grasp_bags_read_back_with_labels_and_actions(grasp_bags):
    demos = load_grasp_demos(grasp_bags, "cuboid")
    assert sorted(d.success for d in demos) == [False, False, True, True, True, True]
    for demo in demos:
        assert demo.states.shape == (len(demo) + 1, 9)
        assert np.all(np.abs(demo.actions) <= 1.0)


def test_bad_grasp_bags_are_refused_by_name_and_left_alone(grasp_bags, tmp_path):
    bags = sorted(p.parent for p in grasp_bags.glob("*/metadata.yaml"))
    success = next(b for b in bags if read_grasp_bag(b, "cuboid").success)
    failure = next(b for b in bags if read_grasp_bag(b, "cuboid").failure_mode == "missed")
    with pytest.raises(ValueError, match="object: the grasp scene has no object 'bottle'"):
        read_grasp_bag(success, "bottle")
    with pytest.raises(GraspBagError, match="labelled for task 'grasp_cuboid'.*not 'grasp_mug'"):
        read_grasp_bag(success, "mug")
    # truncated: the MCAP file cut in half
    cut = tmp_path / "cut"
    shutil.copytree(success, cut)
    mcap = next(cut.glob("*.mcap"))
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    with pytest.raises(GraspBagError, match="truncated or corrupt|no messages|cannot"):
        read_grasp_bag(cut, "cuboid")
    # mislabelled: a missed grasp (the gripper shut on nothing) relabelled a success
    wrong = tmp_path / "wrong"
    shutil.copytree(failure, wrong)
    info = read_bag(wrong).messages["/lff/demo_info"][-1][1]
    demo = read_grasp_bag(failure, "cuboid")
    from lff_common.bags import demo_info_data
    from dataclasses import replace
    rewrite_demo_info(wrong, replace(demo_info_data(info), success=True, failure_mode=""))
    assert np.linalg.norm(demo.states[-1, 3:6] - demo.states[-1, 6:]) < 0.025  # shut
    with pytest.raises(GraspBagError, match="shut on nothing: mislabelled"):
        read_grasp_bag(wrong, "cuboid")
    # NaN action: refused naming the field; the directory loader lists every refused bag
    nan_dir = tmp_path / "nan"
    nan_dir.mkdir()
    contents = read_bag(success)
    states = read_grasp_bag(success, "cuboid")
    from lff_common.bags import demo_info_data as to_data
    actions = contents.messages["/lff/grasp_action"]
    stamp, first = actions[0]
    bad = copy.copy(first)  # what a broken operator interface would send
    bad.position = np.array([np.nan, 0.0, 0.0, 0.0])
    js = contents.messages["/joint_states"]

    def with_first_action(path, action):
        """The successful bag again at ``path``, its first action replaced by ``action``."""
        write_demo_bag(path, JointStates(
            names=list(js[0][1].name), stamps=[m.header.stamp.sec + m.header.stamp.nanosec
                                               * 1e-9 for _, m in js],
            positions=[list(m.position) for _, m in js]),
            to_data(contents.messages["/lff/demo_info"][-1][1]),
            extra={"/lff/grasp_action": [(stamp, action), *actions[1:]]})
    with_first_action(nan_dir / "bad", bad)
    shutil.copytree(success, nan_dir / "good")
    with pytest.raises(GraspBagError, match=r"1 of 2 bags refused:\n.*bad: .*a_x = nan is not "
                                            r"finite"):
        load_grasp_demos(nan_dir, "cuboid")
    # an action stamped with the next state's stamp: refused naming the action and both stamps
    shifted = copy.copy(first)
    shifted.header = copy.deepcopy(js[1][1].header)
    with_first_action(tmp_path / "shifted", shifted)
    with pytest.raises(GraspBagError, match=r"the actions' stamps are not those of the states "
                                            r"they answer: 1 of [0-9]+ differ, the first, "
                                            r"action 0, stamped [0-9.]+ s for state 0 stamped "
                                            r"[0-9.]+ s"):
        read_grasp_bag(tmp_path / "shifted", "cuboid")
    assert read_grasp_bag(nan_dir / "good", "cuboid").success  # nothing lost
    assert len(states) > 0


@pytest.mark.parametrize("beta", [0.0, 1e9])
def test_the_walk_reports_which_term_of_the_posterior_moved_it(grasp_bags, beta):
    demos = load_grasp_demos(grasp_bags, "cuboid")
    successes = [d for d in demos if d.success]
    failures = [d for d in demos if not d.success]
    walk = train("birlf", "cuboid", successes[:3], failures[:2], successes,
                 TrainConfig(episodes=4, eval_every=4, warmup=20, clone_steps=50, updates=5,
                             policy_iteration=5, beta=beta), seed=0)["walk"]
    assert walk["proposals"] == 4 and walk["demo_term_change"] > 0.0
    assert -1.0 <= walk["dU_first"] <= 1.0 and -1.0 <= walk["dU_last"] <= 1.0
    if beta == 0.0:  # the potential is off: it never decides a move
        assert walk["potential_change"] == 0.0 and walk["potential_outweighs"] == 0.0
    else:  # every move that retrained the networks changed dU, and beta makes that decide
        assert walk["potential_change"] > 1e3 and walk["potential_outweighs"] == 1.0


def test_birl_has_no_potential_to_report(grasp_bags):
    demos = load_grasp_demos(grasp_bags, "cuboid")
    successes = [d for d in demos if d.success]
    walk = train("birl", "cuboid", successes[:3], [], successes,
                 TrainConfig(episodes=2, eval_every=2, warmup=20, clone_steps=50, updates=5,
                             policy_iteration=5), seed=0)["walk"]
    assert set(walk) == {"proposals", "accepted", "iterations_per_s"}


def test_a_short_birlf_fit_runs_the_whole_loop(grasp_bags):
    demos = load_grasp_demos(grasp_bags, "cuboid")
    successes = [d for d in demos if d.success]
    failures = [d for d in demos if not d.success]
    result = train("birlf", "cuboid", successes[:3], failures[:2], successes,
                   TrainConfig(episodes=3, eval_every=1, warmup=20, clone_steps=50, updates=5,
                               policy_iteration=5), seed=0)
    assert [c["episode"] for c in result["curve"]] == [1, 2, 3]
    assert result["walk"]["proposals"] == 3
    assert 0 <= result["walk"]["accepted"] <= 3
    assert np.isfinite(result["final"]["mse"]) and np.isfinite(result["final"]["avd"])
    assert result["train_sizes"] == [3, 2]
    again = train("birlf", "cuboid", successes[:3], failures[:2], successes,
                  TrainConfig(episodes=3, eval_every=1, warmup=20, clone_steps=50, updates=5,
                              policy_iteration=5), seed=0)
    assert again["curve"] == result["curve"]  # reproducible from its seed


def test_grasp_demo_refuses_nan_and_out_of_range_actions():
    states = np.zeros((3, 9))
    with pytest.raises(ValueError, match="a_t = nan is not finite"):
        GraspDemo(states, np.array([[0, 0, 0, 0.0], [0, 0, 0, np.nan]]), True, name="x")
    with pytest.raises(ValueError, match=r"a_x = 1.5 is outside \[-1, 1\]"):
        GraspDemo(states, np.array([[1.5, 0, 0, 0.0], [0, 0, 0, 0]]), True, name="x")


def test_the_bc_row_is_the_clone_untouched_by_training(grasp_bags, tmp_path):
    demos = load_grasp_demos(grasp_bags, "cuboid")
    successes = [d for d in demos if d.success]
    config = TrainConfig(episodes=4, eval_every=1, warmup=20, clone_steps=200, updates=5)
    result = train("bc", "cuboid", successes[:3], [], successes, config, seed=0,
                   policy_path=str(tmp_path / "bc.pt"))
    assert len({(c["mse"], c["avd"]) for c in result["curve"]}) == 1  # no episode changed it
    policy = SavedPolicy(str(tmp_path / "bc.pt"))
    states = np.concatenate([d.states[:-1] for d in successes[:3]])
    actions = np.concatenate([d.actions for d in successes[:3]])
    untrained = Agent(states.mean(axis=0), states.std(axis=0), seed=0)
    cloned_error = np.mean([(policy(s) - a) ** 2 for s, a in zip(states, actions)])
    untrained_error = np.mean((untrained.policy_actions(states) - actions) ** 2)
    assert cloned_error < 0.5 * untrained_error


def test_the_oracle_row_trains_on_eq15_itself(grasp_bags):
    demos = load_grasp_demos(grasp_bags, "cuboid")
    successes = [d for d in demos if d.success]
    reward = HullReward([d.states for d in successes])
    states = np.concatenate([d.states for d in demos])
    features = GroundTruthReward(reward).reward_features(torch.as_tensor(states))
    assert features.shape == (len(states), 1)
    np.testing.assert_allclose(features[:, 0].numpy(), reward(states))
    result = train("oracle", "cuboid", successes[:3], [], successes,
                   TrainConfig(episodes=2, eval_every=1, warmup=20, clone_steps=50, updates=5),
                   seed=0)
    assert np.isfinite(result["final"]["mse"]) and result["walk"] == {}


def test_a_terminal_last_state_is_absorbing_in_every_discounted_sum():
    np.testing.assert_allclose(discount_weights(3, 0.9, False), [1.0, 0.9, 0.81])
    np.testing.assert_allclose(discount_weights(3, 0.9, True), [1.0, 0.9, 8.1])
    f = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    np.testing.assert_allclose(discounted_counts(f, 0.9, True), [9.1, 9.0])


def test_the_critic_values_a_terminal_state_as_held_for_ever():
    # one terminal transition, reward 1 in every state: mu = 1 + gamma / (1 - gamma) = 20
    ones = lambda raw: torch.ones(len(raw), 1)  # noqa: E731
    agent = Agent(np.zeros(9), np.ones(9), ones, 1, AgentConfig(critic_lr=1e-2), seed=0)
    buffer = ReplayBuffer()
    buffer.add_trajectory(np.zeros((2, 9)), np.zeros((1, 4)), terminal=True)
    agent.update(np.ones(1), buffer, 1500)
    value = float(agent.mu(np.zeros((1, 9)), np.zeros((1, 4)))[0, 0])
    assert value == pytest.approx(20.0, rel=0.05)


def test_the_actor_step_moves_only_the_action_not_the_critics_view_of_the_state():
    # A critic blind to the action and not trained: no action is better than another, so the
    # actor's step must leave phi and the actor as they are (it raised every state's value by
    # reshaping phi under the critic before).
    agent = Agent(np.zeros(9), np.ones(9), lambda raw: torch.ones(len(raw), 1), 1,
                  AgentConfig(critic_lr=0.0), seed=0)
    with torch.no_grad():
        agent.net.critic[0].weight[:, -4:] = 0.0  # the action's inputs
    before = copy.deepcopy(agent.net.state_dict())
    buffer = ReplayBuffer()
    rng = np.random.default_rng(0)
    buffer.add_trajectory(rng.normal(size=(20, 9)), rng.uniform(-1, 1, (19, 4)), terminal=True)
    agent.update(np.ones(1), buffer, 3)
    for name in ("phi", "actor"):
        for key, value in getattr(agent.net, name).state_dict().items():
            torch.testing.assert_close(value, before[f"{name}.{key}"], msg=f"{name}.{key} moved")
