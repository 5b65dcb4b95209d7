"""Session rules and the session directory (ROS-free)."""
import math

import numpy as np
import pytest

from lff_learner.plotting import plot_session
from lff_learner.session import (SessionDirectory, SessionSettings, grade_weight, read_trial,
                                 update_reward)
from lff_learner.stream import TrialEndRule
from lff_common.bags import (DEMO_INFO_TOPIC, DEMO_INFO_TYPE, JOINT_STATE_TYPE,
                            JOINT_STATES_TOPIC, TRIAL_OUTCOME_TOPIC, TRIAL_OUTCOME_TYPE,
                            BagError, BagRecorder, DemoInfoData, JointStates, TrialOutcomeData,
                            demo_info_message, joint_state_message, trial_outcome_message,
                            write_demo_bag)

JOINT = "wam/shoulder_pitch_joint"


def test_rules_reject_bad_values():
    with pytest.raises(ValueError, match="max_duration"):
        TrialEndRule(max_duration=float("nan"))
    with pytest.raises(ValueError, match="min_speed"):
        TrialEndRule(max_duration=1.0, min_speed=0.0)
    with pytest.raises(ValueError, match="grade"):
        grade_weight(2)
    with pytest.raises(ValueError, match="label_mode"):
        SessionSettings("flipup", "dmm", (), 0, label_mode="robot")


def test_grades_and_rewards_of_updates():
    assert [grade_weight(g) for g in (-1, 0, 1)] == [0.5, 1.0, 2.0]
    assert update_reward(math.nan) == 0.0 and update_reward(0.25) == 0.25


def write_trial(directory: SessionDirectory, trial_id: int, success: bool, grade: int = 0,
                partial: bool = False):
    path = directory.trial_bag(trial_id)
    recorder = BagRecorder(path)
    recorder.add_topic(JOINT_STATES_TOPIC, JOINT_STATE_TYPE)
    recorder.add_topic(DEMO_INFO_TOPIC, DEMO_INFO_TYPE)
    recorder.add_topic(TRIAL_OUTCOME_TOPIC, TRIAL_OUTCOME_TYPE)
    for i, q in enumerate(np.linspace(1.75, 1.3, 50)):
        recorder.write_message(JOINT_STATES_TOPIC, i * 2_000_000,
                               joint_state_message([JOINT], [q], stamp=i * 0.002))
    if partial:
        return recorder  # left open, as a crash leaves it
    mode = "" if success else "too_little"
    recorder.write_message(DEMO_INFO_TOPIC, 100_000_000, demo_info_message(DemoInfoData(
        task="flipup", robot="wam", joints=(JOINT,), labelled=True, success=success,
        failure_mode=mode, reward=0.5, kind="trial")))
    recorder.write_message(TRIAL_OUTCOME_TOPIC, 100_000_000, trial_outcome_message(
        TrialOutcomeData(trial_id=trial_id, task="flipup", robot="wam", success=success,
                         label_source="human", reward=0.5, grade=grade, duration=0.1,
                         bag_path=str(path), failure_mode=mode)))
    return recorder.close()


def test_session_directory_resumes_only_its_own_session(tmp_path):
    settings = SessionSettings("flipup", "dmm", ("/demos/a", "/demos/b"), 3)
    directory = SessionDirectory(tmp_path / "s")
    assert directory.open(settings) is False
    assert directory.open(settings) is True
    with pytest.raises(ValueError, match="holds another session.*method"):
        directory.open(SessionSettings("flipup", "mean", ("/demos/a", "/demos/b"), 3))
    assert directory.model_dir == tmp_path / "s" / "model"


def test_completed_trials_in_order_and_interrupted_ones_discarded(tmp_path):
    directory = SessionDirectory(tmp_path / "s")
    directory.open(SessionSettings("flipup", "dmm", (), 0))
    write_trial(directory, 1, False)
    write_trial(directory, 2, False, grade=1)
    write_trial(directory, 3, False, partial=True)
    assert [r.trial_id for r in directory.completed()] == [1, 2]
    second = directory.completed()[1]
    assert (second.grade, second.weight, second.label_source) == (1, 2.0, "human")
    gone = directory.discard_partials()
    assert [p.name for p in gone] == ["trial_0003.partial"] and not gone[0].exists()
    write_trial(directory, 4, True)
    with pytest.raises(ValueError, match="trial 3 is missing before trial_0004"):
        directory.completed()


def test_a_trial_bag_without_its_outcome_is_refused(tmp_path):
    bag = write_demo_bag(tmp_path / "t", JointStates([JOINT], [0.0, 0.1], [[0.0], [0.1]]),
                              DemoInfoData(task="flipup", robot="wam", joints=(JOINT,)))
    with pytest.raises(BagError, match="/lff/trial_outcome"):
        read_trial(bag)


def test_session_plot_is_written(tmp_path):
    directory = SessionDirectory(tmp_path / "s")
    directory.open(SessionSettings("flipup", "dmm", (), 0))
    demos = []
    for name, scale in (("too_little", 0.5), ("too_much", 1.5)):
        t = np.linspace(0.0, 1.0, 200)
        q = 1.75 - 0.45 * scale * (10 * t**3 - 15 * t**4 + 6 * t**5)
        demos.append(write_demo_bag(
            tmp_path / name, JointStates([JOINT], t, q[:, None]),
            DemoInfoData(task="flipup", robot="wam", joints=(JOINT,), labelled=True,
                         failure_mode=name)))
    write_trial(directory, 1, False)
    write_trial(directory, 2, True)
    path = plot_session(demos, directory.completed(), directory.plot_path, title="flipup, dmm")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000
