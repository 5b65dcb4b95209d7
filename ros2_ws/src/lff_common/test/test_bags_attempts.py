"""Parameter-space attempts in bags: a player's attempts without joint states, a robot trial
with them, read back by our reader and by an independent one, and the checks on bad input."""
import numpy as np
import pytest

from lff_common.bags import (JOINT_STATES_TOPIC, TRIAL_PARAMETERS_TOPIC, BagError, BagRecorder,
                            DemoInfoData, JointStates, ParameterAttempt, TrialOutcomeData,
                            TrialParametersData, read_attempts_bag, read_bag, read_demo_bag,
                            trial_parameters_data, trial_parameters_message,
                            write_attempts_bag)
from lff_common.bags import demo_info_message
from lff_common.bags.layout import DEMO_INFO_TOPIC, DEMO_INFO_TYPE



def independent_messages(bag, topic):
    """The messages on ``topic`` as the mcap + mcap-ros2-support readers decode them."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    (path,) = bag.glob("*.mcap")
    with path.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        return [decoded for _, channel, _, decoded in reader.iter_decoded_messages()
                if channel.topic == topic]

NAMES = ("ball_x", "ball_y", "speed", "angle")


def attempt(trial_id, values, success=False, task="golf_wavy"):
    return ParameterAttempt(
        TrialParametersData(trial_id=trial_id, task=task, names=NAMES, values=values,
                            source="player S", stamp=float(trial_id)),
        TrialOutcomeData(trial_id=trial_id, task=task, robot="putter", success=success,
                         reward=1.0 if success else 0.25,
                         failure_mode="" if success else "short", stamp=trial_id + 0.5))


def player_info(task="golf_wavy"):
    return DemoInfoData(task=task, robot="putter", joints=NAMES, labelled=True, success=True,
                        reward=1.0, demonstrator="S", kind="attempts")


def test_a_players_attempts_round_trip(tmp_path):
    attempts = [attempt(1, [0.8, 0.0, 1.5, 0.1]), attempt(2, [0.9, 0.1, 2.0, 0.05]),
                attempt(3, [0.9, 0.1, 2.3, 0.02], success=True)]
    path = write_attempts_bag(tmp_path / "player_S", player_info(), attempts)
    bag = read_attempts_bag(path)
    assert bag.info == player_info()
    assert [a.parameters.trial_id for a in bag.attempts] == [1, 2, 3]
    np.testing.assert_array_equal(bag.attempts[1].parameters.values, [0.9, 0.1, 2.0, 0.05])
    assert bag.attempts[1].parameters.names == NAMES
    assert bag.attempts[0].outcome == attempts[0].outcome
    assert [a.outcome.success for a in bag.attempts] == [False, False, True]
    # an independent reader decodes the same theta
    assert list(independent_messages(path, TRIAL_PARAMETERS_TOPIC)[2].values) == [
        0.9, 0.1, 2.3, 0.02]
    assert independent_messages(path, DEMO_INFO_TOPIC)[0].kind == "attempts"


def test_a_robot_trial_holds_its_joint_states_beside_its_parameters(tmp_path):
    states = JointStates(names=["putter/aim_joint", "putter/swing_joint"],
                         stamps=np.arange(5) * 0.002, positions=np.zeros((5, 2)))
    info = DemoInfoData(task="golf_wavy", robot="putter", joints=("putter/swing_joint",),
                        labelled=True, kind="trial")
    path = write_attempts_bag(tmp_path / "trial_0001", info, [attempt(1, [1, 0, 2, 0])],
                              joint_states=states)
    assert len(read_demo_bag(path).joint_states) == 5
    assert read_attempts_bag(path).attempts[0].parameters.values.tolist() == [1, 0, 2, 0]
    assert set(read_bag(path).topics) >= {JOINT_STATES_TOPIC, TRIAL_PARAMETERS_TOPIC}


def test_message_conversion_keeps_every_field():
    data = attempt(7, [0.5, -0.2, 1.0, 0.3]).parameters
    back = trial_parameters_data(trial_parameters_message(data))
    assert (back.trial_id, back.task, back.names, back.source, back.proposals, back.stamp) == (
        7, "golf_wavy", NAMES, "player S", 0, 7.0)
    np.testing.assert_array_equal(back.values, data.values)


@pytest.mark.parametrize("bad, message", [
    (dict(values=[1.0, 2.0]), "values must have shape"),
    (dict(values=[1.0, np.nan, 0.0, 0.0]), "finite"),
    (dict(trial_id=0), "trial_id must be >= 1"),
    (dict(names=("a", "a", "b", "c")), "must not repeat"),
])
def test_bad_parameters_are_refused_by_name(bad, message):
    fields = dict(trial_id=1, task="golf_wavy", names=NAMES, values=[0, 0, 1, 0])
    with pytest.raises(ValueError, match=message):
        TrialParametersData(**{**fields, **bad})


def test_inconsistent_attempts_are_refused(tmp_path):
    with pytest.raises(ValueError, match="cannot go with the outcome"):
        ParameterAttempt(attempt(1, [0, 0, 1, 0]).parameters, attempt(2, [0, 0, 1, 0]).outcome)
    with pytest.raises(ValueError, match="trial ids must increase"):
        write_attempts_bag(tmp_path / "b", player_info(),
                           [attempt(2, [0, 0, 1, 0]), attempt(1, [0, 0, 1, 0])])
    with pytest.raises(ValueError, match="of task 'golf_arctan'"):
        write_attempts_bag(tmp_path / "b", player_info(),
                           [attempt(1, [0, 0, 1, 0], task="golf_arctan")])
    with pytest.raises(ValueError, match="at least one attempt"):
        write_attempts_bag(tmp_path / "b", player_info(), [])


def test_a_bag_without_parameters_is_not_a_bag_of_attempts(tmp_path):
    with BagRecorder(tmp_path / "empty") as bag:
        bag.add_topic(DEMO_INFO_TOPIC, DEMO_INFO_TYPE)
        bag.write_message(DEMO_INFO_TOPIC, 0, demo_info_message(player_info()))
    with pytest.raises(BagError, match="no messages on /lff/trial_parameters"):
        read_attempts_bag(tmp_path / "empty")
