"""Simulated players: they try until they succeed, the same seed gives the same attempts, a
golfer corrects the aim and the speed by the miss seen, and their attempts make a bag."""
import dataclasses
import math

import numpy as np
import pytest

from lff_common.bags import read_attempts_bag, write_attempts_bag
from lff_sim_bridge.platforms import get_platform
from lff_sim_bridge.tasks.greens import HOLE
from lff_teach.players import PLAYERS, Profile, _Golfer, attempts_record, play


@pytest.fixture(scope="module")
def abstract():
    return get_platform("abstract_4d")


@pytest.mark.parametrize("profile", PLAYERS, ids=lambda p: p.name)
def test_every_player_tries_until_they_succeed(abstract, profile):
    attempts = play(profile, abstract, seed=1)
    assert attempts[-1].outcome.success
    assert not any(a.outcome.success for a in attempts[:-1])
    assert len(attempts) > 20      # [GB12]: the abstract 4-D space took people over 50
    again = play(profile, abstract, seed=1)
    assert [a.parameters.tolist() for a in again] == [a.parameters.tolist() for a in attempts]


def test_a_player_who_cannot_succeed_says_so(abstract):
    with pytest.raises(ValueError, match="player S did not succeed at abstract_4d in 3"):
        play(PLAYERS[0], abstract, seed=1, max_attempts=3)


def test_a_golfer_aims_at_the_hole_and_corrects_by_the_miss():
    platform = get_platform("golf_wavy_2d")
    steady = Profile("T", 0.0, 1.0, 1.0, 0.0, 0.6, 10, "a test golfer")
    golfer = _Golfer(steady, platform, np.random.default_rng(0))
    speed, angle = golfer.intended()
    to_hole = HOLE - np.array(platform.task.ball_place())
    assert angle == pytest.approx(math.atan2(to_hole[1], to_hole[0]))
    first = platform.attempt([speed, angle])
    along, across = first.observation.errors()
    assert first.outcome.failure_mode == "short" and along < 0
    golfer.react(first)
    speed2, angle2 = golfer.intended()
    assert speed2 > speed                              # short: hit harder
    assert np.sign(angle2 - angle) == -np.sign(across)  # ended left: aim right
    second = platform.attempt([speed2, angle2])
    assert abs(second.observation.errors()[0]) < abs(along)


def test_a_players_attempts_make_their_bag(abstract, tmp_path):
    attempts = play(PLAYERS[3], abstract, seed=2)
    info, records = attempts_record(PLAYERS[3], abstract, attempts)
    bag = read_attempts_bag(write_attempts_bag(tmp_path / "player_J", info, records))
    assert bag.info.kind == "attempts" and bag.info.demonstrator == "J" and bag.info.success
    assert bag.info.robot == "none" and bag.info.joints == ("p1", "p2", "p3", "p4")
    assert len(bag.attempts) == len(attempts)
    np.testing.assert_array_equal(bag.attempts[-1].parameters.values, attempts[-1].parameters)
    assert [a.outcome.reward for a in bag.attempts] == [a.outcome.reward for a in attempts]


def test_profiles_are_checked():
    with pytest.raises(ValueError, match="improvement must be in"):
        dataclasses.replace(PLAYERS[0], improvement=1.5)
    with pytest.raises(ValueError, match="patience must be >= 1"):
        dataclasses.replace(PLAYERS[0], patience=0)
