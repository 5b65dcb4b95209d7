"""The session loop against small fakes: what it does with trials the learner cannot merge."""
import logging
import math

from lff_common.outcome import SessionStatus
from lff_learner.runner import MAX_REPEATS, AutoLabeller, MemoryStore, SessionRunner, Unmergeable, \
    Verdict
from lff_learner.server import ModelSummary
from lff_learner.session import SessionSettings, TrialRecord
from lff_learner.stream import StreamSummary

SETTINGS = SessionSettings(task="flipup", method="dmm", demo_bags=("a", "b"), seed=1)
MODEL = ModelSummary(fitted=True, method="dmm", joints=("j",), n_components=2, n_points=10,
                     total_weight=10.0, log_likelihood=0.0, bic=0.0, n_updates=0,
                     checkpoint="", max_trial_duration=1.0, reward_weighted=False,
                     sources=("a", "b"), message="fitted")


class StillLearner:
    """A learner that refuses every trial (the robot never moved): its model never changes."""

    def status(self):
        return MODEL

    def fit(self, settings):
        return MODEL

    def update(self, record, reward):
        raise Unmergeable("the trial moves for 0 samples")


class Run:
    def __init__(self, fingerprint, success):
        self.verdict = Verdict(success, "" if success else "fell", math.nan, "", 1.0, 1.0, "wam")
        self.summary = StreamSummary(10, 0, 1.0, 0.5, 0.5, 1.0, 0.0, "rest",
                                     fingerprint=fingerprint)
        self.stop_reason = "rest"
        self.kept = self.discarded = False

    def keep(self, info, outcome):
        self.kept = True
        return TrialRecord(outcome.trial_id, "", outcome.success, outcome.failure_mode,
                           outcome.reward, 0, "auto", 1.0, "")

    def discard(self):
        self.discarded = True


class World:
    def __init__(self, fingerprints, successes=()):
        self.fingerprints, self.successes, self.runs = list(fingerprints), set(successes), []

    def run_trial(self, trial_id, settings, model, bag):
        self.runs.append(Run(self.fingerprints[len(self.runs)], len(self.runs) in self.successes))
        return self.runs[-1]

    def recover(self):
        pass


def run(world, max_trials):
    return SessionRunner(StillLearner(), world, AutoLabeller(),
                         logging.getLogger("test")).run(SETTINGS, MemoryStore(), max_trials)


def test_a_trial_repeating_the_one_before_on_an_unchanged_model_is_not_counted():
    world = World(["aa", "aa", "bb", "cc"], successes={3})
    result = run(world, max_trials=3)
    assert result.status == SessionStatus.SUCCEEDED
    assert [r.trial_id for r in result.records] == [1, 2, 3]    # four ran, three counted
    assert [r.discarded for r in world.runs] == [False, True, False, False]
    assert result.first_success == 3


def test_trials_that_keep_repeating_end_the_session_with_the_reason():
    world = World(["aa"] * (MAX_REPEATS + 1))
    result = run(world, max_trials=30)
    assert result.status == SessionStatus.FAILED
    assert "first_step random" in result.message
    assert len(world.runs) == MAX_REPEATS + 1 and len(result.records) == 1


def test_distinct_trials_on_an_unchanged_model_all_count():
    world = World([f"{i:02x}" for i in range(5)])
    result = run(world, max_trials=5)
    assert result.status == SessionStatus.NO_SUCCESS and len(result.records) == 5
    assert not any(r.discarded for r in world.runs)
