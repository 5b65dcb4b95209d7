"""Parameter-space sessions through the one session runner, in process: one theta per trial
drawn from the model, the records and bags that carry it, resuming, golf trials recorded with
the putter's motion, and sessions that cannot run."""
import numpy as np
import pytest

from lff_common.bags import (DemoInfoData, ParameterAttempt, TrialOutcomeData,
                             TrialParametersData, read_attempts_bag, read_demo_bag,
                             write_attempts_bag)
from lff_common.outcome import SessionStatus
from lff_learner.inprocess import run_session
from lff_learner.paramspace.learner import ParameterLearner
from lff_learner.session import SessionDirectory, SessionSettings, read_trial
from lff_sim_bridge.platforms import get_platform


def player_bag(path, task, thetas):
    """A player's bag of the attempts ``thetas`` on ``task`` (run on its platform)."""
    platform = get_platform(task)
    attempts = []
    for k, theta in enumerate(thetas, start=1):
        o = platform.attempt(theta).outcome
        attempts.append(ParameterAttempt(
            TrialParametersData(trial_id=k, task=task, names=platform.space.names,
                                values=theta, stamp=float(k)),
            TrialOutcomeData(trial_id=k, task=task, robot=platform.robot, success=o.success,
                             reward=o.reward, failure_mode=o.failure_mode, stamp=k + 0.5)))
    info = DemoInfoData(task=task, robot=platform.robot, joints=platform.space.names,
                        labelled=True, demonstrator="T", kind="attempts")
    return str(write_attempts_bag(path, info, attempts))


@pytest.fixture(scope="module")
def abstract_bag(tmp_path_factory):
    rng = np.random.default_rng(0)
    goal = get_platform("abstract_4d").goal
    thetas = np.clip(goal + rng.normal(0, 0.15, (12, 4)), 0, 1)
    thetas[-1] = goal  # the last attempt succeeds and is left out of the model
    return player_bag(tmp_path_factory.mktemp("players") / "player_T", "abstract_4d", thetas)


def test_every_trial_draws_its_theta_from_the_model(abstract_bag):
    result = run_session("abstract_4d", "multidonut", [abstract_bag], seed=3, max_trials=25,
                         model="last")
    records = result.records
    assert records and all(len(r.parameters) == 4 for r in records)
    theta = np.array([r.parameters for r in records])
    assert np.all((theta >= 0) & (theta <= 1))
    learner = ParameterLearner(get_platform("abstract_4d").space, "last", log=_Quiet())
    learner.fit(SessionSettings("abstract_4d", "multidonut", (abstract_bag,), 3, model="last"))
    assert learner.model.attempts.shape == (11, 4)    # the success is not a failure to avoid
    for record in records[:3]:
        np.testing.assert_array_equal(learner.draw(record.trial_id, 3).value, record.parameters)
    again = run_session("abstract_4d", "multidonut", [abstract_bag], seed=3, max_trials=25,
                        model="last")
    assert [r.parameters for r in again.records] == [r.parameters for r in records]
    other = run_session("abstract_4d", "multidonut", [abstract_bag], seed=4, max_trials=3,
                        model="last")
    assert other.records[0].parameters != records[0].parameters


def test_a_resumed_session_draws_what_the_whole_one_would(abstract_bag, tmp_path):
    whole = run_session("abstract_4d", "multidonut", [abstract_bag], seed=1, max_trials=6,
                        model="incremental", session_dir=tmp_path / "whole")
    run_session("abstract_4d", "multidonut", [abstract_bag], seed=1, max_trials=3,
                model="incremental", session_dir=tmp_path / "parts")
    resumed = run_session("abstract_4d", "multidonut", [abstract_bag], seed=1, max_trials=6,
                          model="incremental", session_dir=tmp_path / "parts")
    assert [r.parameters for r in resumed.records] == [r.parameters for r in whole.records]
    stored = SessionDirectory(tmp_path / "parts").completed()
    assert [r.parameters for r in stored] == [r.parameters for r in whole.records]
    bag = read_attempts_bag(stored[0].bag_path)
    assert bag.info.kind == "trial" and bag.attempts[0].parameters.source == \
        "multidonut incremental"
    assert bag.attempts[0].parameters.proposals >= 1


def test_a_golf_trial_is_recorded_with_the_putters_motion(tmp_path):
    bag = player_bag(tmp_path / "player_T", "golf_wavy_2d", [[1.0, 0.3], [1.6, -0.2]])
    result = run_session("golf_wavy_2d", "multidonut", [bag], seed=2, max_trials=1,
                         model="fixed", session_dir=tmp_path / "session")
    (record,) = result.records
    demo = read_demo_bag(record.bag_path)
    assert demo.info.joints == ("putter/aim_joint", "putter/swing_joint")
    assert demo.info.robot == "putter" and len(demo.joint_states) > 300
    assert read_trial(record.bag_path).parameters == record.parameters
    swing = demo.joint_states.positions[:, 1]
    assert swing[0] < 0.0 < swing.max()            # back, then through the ball


def test_sessions_that_cannot_run(abstract_bag, tmp_path):
    with pytest.raises(ValueError, match="model must be one of positive, fixed"):
        run_session("abstract_4d", "multidonut", [abstract_bag], seed=1, max_trials=2,
                    model="best")
    with pytest.raises(ValueError, match="unknown platform 'minigolf'"):
        run_session("minigolf", "multidonut", [abstract_bag], seed=1, max_trials=2,
                    model="last")
    wrong = run_session("golf_wavy", "multidonut", [abstract_bag], seed=1, max_trials=2,
                        model="last")
    assert wrong.status == SessionStatus.FAILED
    assert "attempts at 'abstract_4d', the session's task is 'golf_wavy'" in wrong.message


class _Quiet:
    def info(self, message):
        pass

    def warning(self, message):
        pass
