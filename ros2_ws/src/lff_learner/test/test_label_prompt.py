"""The person's label prompt (ros2 run lff_learner label, demo --labels human)."""
import math

from lff_msgs.msg import TrialOutcome
from lff_learner.nodes.label import prompt_label


def test_prompt_asks_until_the_answers_are_valid():
    pending = TrialOutcome(trial_id=4, task="flipup", success=False, failure_mode="too_much",
                           reward=0.3)
    answers = iter(["maybe", "n", "sideways", "b", "it flew far"])
    said = []
    request = prompt_label(pending, ask=lambda _q: next(answers), say=said.append)
    assert (request.trial_id, request.success, request.grade) == (4, False, 1)
    assert request.note == "it flew far" and math.isnan(request.reward)
    assert "trial 4 of flipup ended; the sim says failure (too_much), reward 0.300" == said[0]
    assert "  please answer y or n" in said and "  please answer b, n or w" in said


def test_enter_means_no_change():
    answers = iter(["y", "", ""])
    request = prompt_label(TrialOutcome(trial_id=1, reward=math.nan), ask=lambda _q: next(answers),
                           say=lambda _s: None)
    assert request.success and request.grade == 0 and request.note == ""
