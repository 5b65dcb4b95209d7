"""The trial manager over DDS with the real sim bridge and learner processes: labelled sessions,
the baseline that keeps failing, resuming after a node is killed, and bad labels."""
import dataclasses
import math
import shutil
import signal
import threading
import time

import numpy as np
import pytest

from lff_msgs.action import RunSession
from lff_msgs.msg import TrialOutcome
from lff_msgs.srv import FitModel, LabelTrial, QueryVelocity
from lff_common import interfaces
from lff_common.ros.qos import profile
from lff_common.outcome import ExitCode
from lff_learner.checkpoints import CheckpointStore
from lff_learner.inprocess import learner_config, run_session
from lff_learner.server import fit_from_bags, merge_trial
from lff_learner.session import SessionDirectory, read_trial, update_reward


def start_nodes(launch, session_dir, method="dmm", seed=1, lockstep_timeout=0.2):
    launch.run("lff_sim_bridge", "sim", name="sim", wait_node="sim_bridge",
               params={"robot": "wam", "task": "flipup", "seed": seed,
                       "lockstep_timeout": lockstep_timeout})
    launch.run("lff_learner", "learner", name="learner", wait_node="learner",
               params={"method": method, "seed": seed,
                       "model_dir": str(SessionDirectory(session_dir).model_dir)})
    launch.run("lff_learner", "trial_manager", name="trial_manager", wait_node="trial_manager")


def goal(bags, session_dir, **kw):
    return dict(task="flipup", demo_bags=bags, session_dir=str(session_dir), seed=1, **kw)


def test_mean_baseline_keeps_failing(ros, session_client, launch, tmp_path, flipup_demo_bags):
    start_nodes(launch, tmp_path / "s", method="mean")
    session = session_client()
    assert session.send(**goal(flipup_demo_bags, tmp_path / "s", method="mean",
                               max_trials=4)).accepted
    result = session.result()
    assert not result.success and result.trials == 4, result.message
    assert result.status == RunSession.Result.STATUS_NO_SUCCESS
    assert [fb.trial_id for fb in session.feedback] == [1, 2, 3, 4]
    assert not any(fb.success for fb in session.feedback)
    records = SessionDirectory(tmp_path / "s").completed()
    assert [r.trial_id for r in records] == [1, 2, 3, 4]
    assert all(r.label_source == "auto" for r in records)


def test_human_labels_drive_the_session(ros, session_client, launch, tmp_path, flipup_demo_bags):
    start_nodes(launch, tmp_path / "s")
    pending = ros.subscribe(TrialOutcome, "/trial_manager/pending_label",
                            profile(interfaces.STATUS_QOS),
                            wait_for_publishers=1)
    labels = ros.client(LabelTrial, "/trial_manager/label_trial")
    session = session_client()
    # nothing waits for a label yet
    early = ros.call(labels, LabelTrial.Request(trial_id=1, success=False, reward=math.nan))
    assert not early.ok and "no trial is waiting" in early.message
    assert session.send(**goal(flipup_demo_bags, tmp_path / "s", label_mode="human",
                               max_trials=5)).accepted
    answers = [(False, TrialOutcome.GRADE_NO_CHANGE), (False, TrialOutcome.GRADE_BETTER),
               (True, TrialOutcome.GRADE_BETTER)]
    for trial_id, (success, grade) in enumerate(answers, start=1):
        waiting = pending.wait_for(predicate=lambda m: m and m[-1].trial_id == trial_id,
                                   timeout=120)[-1]
        assert waiting.label_source == "auto" and "the sim's verdict" in waiting.note
        wrong = ros.call(labels, LabelTrial.Request(trial_id=trial_id + 7, success=True,
                                                    reward=math.nan))
        assert not wrong.ok and f"trial {trial_id} is the one waiting" in wrong.message
        bad_grade = ros.call(labels, LabelTrial.Request(trial_id=trial_id, grade=3,
                                                        reward=math.nan))
        assert not bad_grade.ok and "grade" in bad_grade.message
        reply = ros.call(labels, LabelTrial.Request(trial_id=trial_id, success=success,
                                                    grade=grade, reward=math.nan,
                                                    note=f"person {trial_id}"))
        assert reply.ok, reply.message
    result = session.result()
    assert result.success and result.first_success == 3 and result.trials == 3
    records = SessionDirectory(tmp_path / "s").completed()
    assert [(r.success, r.grade, r.label_source) for r in records] == [
        (False, 0, "human"), (False, 1, "human"), (True, 1, "human")]
    assert records[1].note == "person 2" and records[1].weight == 2.0


def mean_session_under_way(ros, session_client, launch, tmp_path, bags, max_trials,
                           trials_done):
    """A mean session of the three nodes, once ``trials_done`` trials have ended: the session,
    the outcome subscription and the learner's process."""
    start_nodes(launch, tmp_path / "s", method="mean")
    outcomes = ros.subscribe(TrialOutcome, "/trial_manager/trial_outcome",
                             wait_for_publishers=1)
    session = session_client()
    assert session.send(**goal(bags, tmp_path / "s", method="mean",
                               max_trials=max_trials)).accepted
    outcomes.wait_for(trials_done, timeout=120)
    return session, outcomes, next(p for p in launch.processes if p.name == "learner")


def test_learner_killed_mid_session_resumes_without_losing_a_trial(ros, session_client, launch,
                                                                   tmp_path, flipup_demo_bags):
    session, outcomes, learner = mean_session_under_way(ros, session_client, launch, tmp_path,
                                                        flipup_demo_bags, max_trials=6,
                                                        trials_done=2)
    launch.kill(learner)
    launch.run("lff_learner", "learner", name="learner_again", wait_node="learner",
               params={"method": "mean", "seed": 1,
                       "model_dir": str(SessionDirectory(tmp_path / "s").model_dir)})
    result = session.result()
    assert result.trials == 6, result.message
    records = SessionDirectory(tmp_path / "s").completed()
    assert [r.trial_id for r in records] == [1, 2, 3, 4, 5, 6]
    assert [read_trial(b).trial_id for b in result.bag_paths] == [1, 2, 3, 4, 5, 6]
    restarted = launch.processes[-1].log_text()
    assert "resumed" in restarted
    manager = next(p for p in launch.processes if p.name == "trial_manager").log_text()
    # the manager says what it lost
    assert any(s in manager for s in ("went away", "no reply", "not available")), manager
    # the model holds every failed trial exactly once: 6 updates, never a 7th
    assert "update 6;" in restarted and "update 7;" not in restarted + manager


def test_restarted_manager_continues_the_session(ros, session_client, launch, tmp_path,
                                                 flipup_demo_bags):
    start_nodes(launch, tmp_path / "s", method="mean")
    outcomes = ros.subscribe(TrialOutcome, "/trial_manager/trial_outcome",
                             wait_for_publishers=1)
    session = session_client()
    assert session.send(**goal(flipup_demo_bags, tmp_path / "s", method="mean",
                               max_trials=3)).accepted
    outcomes.wait_for(1, timeout=120)
    manager = next(p for p in launch.processes if p.name == "trial_manager")
    launch.kill(manager)
    done_before = len(SessionDirectory(tmp_path / "s").completed())
    assert done_before >= 1
    launch.run("lff_learner", "trial_manager", name="trial_manager_again",
               wait_node="trial_manager")
    again = session_client()
    assert again.send(**goal(flipup_demo_bags, tmp_path / "s", method="mean",
                             max_trials=3)).accepted
    result = again.result()
    assert result.trials == 3
    assert [fb.trial_id for fb in again.feedback] == list(range(done_before + 1, 4))
    assert [r.trial_id for r in SessionDirectory(tmp_path / "s").completed()] == [1, 2, 3]
    # a session directory answers only to its own settings
    other = session_client()
    assert other.send(**goal(flipup_demo_bags, tmp_path / "s", method="dmm",
                             max_trials=3)).accepted
    refused = other.result()
    assert not refused.success and "holds another session" in refused.message


def query_load(ros, stop):
    client = ros.client(QueryVelocity, "/learner/query_velocity")
    while not stop.is_set():
        try:
            ros.call(client, QueryVelocity.Request(position=[1.5], previous=[]), timeout=5.0)
        except TimeoutError:
            pass  # an answer lost under load: the load goes on


# The same session in process (lff_learner.inprocess, what the experiments run) and over DDS:
# the same trials, labels and rewards, whatever the session's outcome. One seed (5: the one
# whose trials once differed over DDS, a recording defect); a second seed cost 30 s of the suite.
@pytest.mark.parametrize("seed", [5])
def test_auto_labelled_dmm_session_is_the_in_process_session(ros, session_client, launch,
                                                             tmp_path, flipup_demo_bags, seed):
    # lockstep_timeout 2 s: a learner stalled by a loaded machine must not let the sim free-run
    # inside a trial (it did for 0.1 s at 0.2 s, and the trials differed from in process)
    start_nodes(launch, tmp_path / "s", method="dmm", seed=seed, lockstep_timeout=2.0)
    session = session_client()
    assert session.send(**dict(goal(flipup_demo_bags, tmp_path / "s", max_trials=4),
                               seed=seed)).accepted
    # two clients query the learner all along: streaming never waits on them
    stop = threading.Event()
    load = [threading.Thread(target=query_load, args=(ros, stop), daemon=True)
            for _ in range(2)]
    for thread in load:
        thread.start()
    try:
        result = session.result(timeout=600)
    finally:
        stop.set()
        for thread in load:
            thread.join(30)
    alone = run_session("flipup", "dmm", flipup_demo_bags, seed=seed, max_trials=4)
    assert result.status == int(alone.status), result.message
    assert result.first_success == alone.first_success
    assert (tmp_path / "s" / "session.png").is_file()
    assert read_trial(result.bag_paths[-1]).success == bool(alone.first_success)
    assert [(r.success, r.failure_mode) for r in alone.records] == \
        [(fb.success, fb.failure_mode) for fb in session.feedback]
    np.testing.assert_allclose([fb.reward for fb in session.feedback],
                               [r.reward for r in alone.records], rtol=1e-9)
    # Over DDS the learner also answers the few states that arrive between the verdict and
    # the manager's ~/stop_trial (the trial itself ends at the verdict, as in process), so the
    # mean exploration over the stream differs a little.
    np.testing.assert_allclose([fb.exploration for fb in session.feedback], alone.exploration,
                               rtol=1e-2)


def test_power_session_over_dds_is_power_in_process(ros, session_client, launch, tmp_path,
                                                    flipup_demo_bags):
    """PoWER with rewards ([GB12] Sect. 4.3, make demo --method power --reward) through the
    nodes: the first trial is the in-process session's (the same fit and the same draw of its
    parameters), and the learner's model after the session is what PoWER in process makes of
    the same demonstrations and the session's recorded trials. Later trials are not compared
    one by one: over DDS under load the sim's lockstep can take an extra command at a trial's
    start (the sim bridge's caveat), and PoWER, unlike the DMM's near-identical slow trials,
    turns that difference into different rewards."""
    start_nodes(launch, tmp_path / "s", method="power", seed=1, lockstep_timeout=2.0)
    session = session_client()
    assert session.send(**goal(flipup_demo_bags, tmp_path / "s", max_trials=3,
                               method="power", reward_mode=True)).accepted
    result = session.result(timeout=600)
    records = SessionDirectory(tmp_path / "s").completed()
    assert len(records) == len(session.feedback) == len(result.bag_paths) >= 1
    alone = run_session("flipup", "power", flipup_demo_bags, seed=1, max_trials=1,
                        reward_mode=True)
    assert (records[0].success, records[0].failure_mode) == \
        (alone.records[0].success, alone.records[0].failure_mode)
    assert records[0].reward == pytest.approx(alone.records[0].reward, rel=1e-9)
    # the model the learner served last, against PoWER in process on the same data
    _, served, _ = CheckpointStore(SessionDirectory(tmp_path / "s").model_dir).latest()
    config = learner_config(method="power", seed=1)
    model = fit_from_bags(flipup_demo_bags, [], None, dataclasses.asdict(config), True)
    for record in records:
        if not record.success:
            model = merge_trial(model, record.bag_path, None, None, dict(
                reward=update_reward(record.reward), random_state=0))
    assert served.method == "power" and len(served.rollouts) == len(model.rollouts)
    np.testing.assert_allclose(served.rollouts.rewards, model.rollouts.rewards, rtol=1e-9)
    np.testing.assert_allclose(served.rollouts.thetas, model.rollouts.thetas, rtol=1e-9,
                               atol=1e-12)
    # PoWER without rewards is refused by name, and the learner keeps serving its model
    refused = ros.call(ros.client(FitModel, "/learner/fit"), FitModel.Request(
        bag_paths=flipup_demo_bags, method="power", seed=1, reward_weighted=False))
    assert not refused.ok and "reward_weighted" in refused.message
    assert refused.status.fitted and refused.status.method == "power"
    assert refused.status.n_updates == served.n_updates


def test_unset_goal_fields_take_the_parameters_and_set_ones_win_even_at_zero(
        ros, session_client, launch, tmp_path, flipup_demo_bags):
    launch.run("lff_sim_bridge", "sim", name="sim", wait_node="sim_bridge",
               params={"robot": "wam", "task": "flipup"})
    launch.run("lff_learner", "learner", name="learner", wait_node="learner",
               params={"method": "mean", "model_dir": str(tmp_path / "m")})
    launch.run("lff_learner", "trial_manager", name="trial_manager", wait_node="trial_manager",
               params={"seed": 7, "reward_mode": True, "method": "mean", "max_trials": 1})
    session = session_client()
    # seed 0 and reward off, asked for explicitly, win over the parameters' 7 and on
    assert session.send(task="flipup", demo_bags=flipup_demo_bags,
                        session_dir=str(tmp_path / "zero"), seed=0,
                        reward_mode=RunSession.Goal.REWARD_OFF).accepted
    result = session.result()
    assert result.status == RunSession.Result.STATUS_NO_SUCCESS and result.trials == 1
    settings = SessionDirectory(tmp_path / "zero").settings()
    assert (settings.seed, settings.reward_mode, settings.method) == (0, False, "mean")
    # left unset, they are the parameters'
    unset = session_client()
    assert unset.send(task="flipup", demo_bags=flipup_demo_bags,
                      session_dir=str(tmp_path / "params")).accepted
    unset.result()
    settings = SessionDirectory(tmp_path / "params").settings()
    assert (settings.seed, settings.reward_mode) == (7, True)
    # a field out of its range is refused with its name, as a failed session
    bad = session_client()
    assert bad.send(task="flipup", demo_bags=flipup_demo_bags, seed=-5,
                    session_dir=str(tmp_path / "bad")).accepted
    refused = bad.result()
    assert refused.status == RunSession.Result.STATUS_FAILED
    assert "seed must be >= 0 or -1" in refused.message


@pytest.mark.parametrize("params, status", [
    ({"method": "mean", "max_trials": 1}, ExitCode.NOT_AS_INTENDED),
    ({"demo_bags": ["/no/such/bag"]}, ExitCode.NOT_DONE),
])
def test_autostart_exit_status_says_how_the_session_ended(ros, launch, tmp_path,
                                                          flipup_demo_bags, params, status):
    launch.run("lff_sim_bridge", "sim", name="sim", wait_node="sim_bridge",
               params={"robot": "wam", "task": "flipup"})
    launch.run("lff_learner", "learner", name="learner", wait_node="learner",
               params={"method": "mean", "model_dir": str(tmp_path / "m")})
    manager = launch.run("lff_learner", "trial_manager", name="trial_manager",
                         params={"autostart": True, "demo_bags": flipup_demo_bags,
                                 "session_dir": str(tmp_path / "s"), **params})
    ros.wait_until(lambda: not manager.running(), 120.0, "the session to end")
    assert manager.poll() == status, manager.log_text()


def test_a_learner_that_cannot_store_its_model_ends_the_session_without_spending_trials(
        ros, session_client, launch, tmp_path, flipup_demo_bags):
    start_nodes(launch, tmp_path / "s", method="mean")
    model_dir = SessionDirectory(tmp_path / "s").model_dir
    fit = ros.client(FitModel, "/learner/fit")
    assert ros.call(fit, FitModel.Request(bag_paths=flipup_demo_bags, method="mean",
                                          seed=1)).ok
    shutil.rmtree(model_dir)
    model_dir.write_text("the disk went away")  # every checkpoint write fails from now on
    session = session_client()
    assert session.send(**goal(flipup_demo_bags, tmp_path / "s", method="mean",
                               max_trials=6)).accepted
    result = session.result()
    assert result.status == RunSession.Result.STATUS_FAILED, result.message
    assert "cannot store its model" in result.message and result.trials == 1


def test_a_learner_restarted_at_once_costs_the_session_no_long_wait(ros, session_client, launch,
                                                                    tmp_path, flipup_demo_bags):
    session, outcomes, learner = mean_session_under_way(ros, session_client, launch, tmp_path,
                                                        flipup_demo_bags, max_trials=4,
                                                        trials_done=1)
    learner.signal_group(signal.SIGKILL)  # and at once a new one, before the graph forgets it
    learner.popen.wait(10)
    launch.run("lff_learner", "learner", name="learner_again",
               params={"method": "mean", "seed": 1,
                       "model_dir": str(SessionDirectory(tmp_path / "s").model_dir)})
    restarted = time.monotonic()
    result = session.result()
    assert result.trials == 4 and result.status == RunSession.Result.STATUS_NO_SUCCESS
    # a call lost with the old learner used to wait out its 30 s timeout
    assert time.monotonic() - restarted < 25.0
    assert [r.trial_id for r in SessionDirectory(tmp_path / "s").completed()] == [1, 2, 3, 4]
