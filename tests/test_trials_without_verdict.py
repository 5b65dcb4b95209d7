"""Trials that no verdict ends (a person labels them, a real arm has no task monitor): the
learner's own stop rules must end every one, inside the robot's limits and the demonstrated
region. In process: the learner's server and trial stream on the MuJoCo sim, whose verdict is
ignored (its world goes on after the task is decided)."""
import logging

import numpy as np
import pytest

from lff_learner.inprocess import learner_config
from lff_learner.server import ModelServer
from lff_learner.stream import LEFT_REGION
from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.task import get_task

OWN_RULES = ("the commanded speed stayed below", "1.5 x the longest demonstration", LEFT_REGION)


@pytest.fixture(scope="module")
def server(flipup_demo_bags):
    server = ModelServer(learner_config(), logging.getLogger("test"))
    answer = server.fit(flipup_demo_bags, "dmm", [], 1, 8, 5, 1, False)
    assert answer.ok, answer.message
    return server


@pytest.mark.parametrize("trial", range(6))
def test_the_learners_own_rules_end_every_trial_within_the_limits(server, trial):
    model = server.model
    limits = model.limits
    sim = Simulation("wam", get_task("flipup"), seed=trial)
    sim.reset(seed=trial)
    names = list(sim.joint_names)
    assert server.start_trial().ok
    stream = server.stream
    period_ns = round(sim.control_period * 1e9)
    cap = int(1.5 * model.max_duration / sim.control_period) + 10
    state = sim.joint_state()
    for step in range(cap):
        velocity = stream.command(names, state.position, step * period_ns)
        if velocity is None:
            break
        assert np.all(np.abs(velocity) <= limits.velocity + 1e-12)
        state = sim.step(velocity)            # no verdict is looked at
    else:
        pytest.fail(f"the stream was still commanding after {cap} states")
    _, summary = server.stop_trial()
    assert any(rule in summary.stop_reason for rule in OWN_RULES), summary.stop_reason
    envelope = model.envelope()
    # one control period of motion at the limit is as far as a state can get past the envelope
    assert summary.max_excursion <= envelope.margin.max() + limits.velocity.max() * 0.002
    assert summary.peak_limit_fraction > 0.0
