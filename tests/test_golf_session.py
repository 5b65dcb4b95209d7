"""A parameter-space session over DDS: the trial manager draws one theta per trial, the sim
bridge's putter plays it on the golf task, and the trials equal the in-process session's; bad
input (a theta of the wrong length or out of range, an unknown model, a task the method cannot
run) gets a clear answer and the nodes keep serving."""
import threading

import numpy as np

from lff_common.bags import (DemoInfoData, ParameterAttempt, TrialOutcomeData,
                             TrialParametersData, read_attempts_bag, write_attempts_bag)
from lff_common.ros.goals import GoalSender
from lff_learner.inprocess import run_session
from lff_learner.session import SessionDirectory
from lff_msgs.action import RunSession
from lff_msgs.srv import ResetSim
from lff_sim_bridge.platforms import get_platform

TASK = "golf_wavy_2d"


def player_bag(path):
    """Two failed attempts of a person at the 2-parameter golf."""
    platform = get_platform(TASK)
    attempts = []
    for k, theta in enumerate(([1.0, 0.3], [1.6, -0.2]), start=1):
        o = platform.attempt(theta).outcome
        assert not o.success
        attempts.append(ParameterAttempt(
            TrialParametersData(trial_id=k, task=TASK, names=platform.space.names,
                                values=theta, stamp=float(k)),
            TrialOutcomeData(trial_id=k, task=TASK, robot="putter", success=False,
                             reward=o.reward, failure_mode=o.failure_mode, stamp=k + 0.5)))
    info = DemoInfoData(task=TASK, robot="putter", joints=platform.space.names, labelled=True,
                        demonstrator="T", kind="attempts")
    return str(write_attempts_bag(path, info, attempts))


def result_of(sender, goal, timeout=300):
    handle = sender.send(RunSession.Goal(**goal))
    assert handle is not None and handle.accepted
    done = threading.Event()
    future = sender.get_result_async(handle)
    future.add_done_callback(lambda _f: done.set())
    assert done.wait(timeout), "no result from the trial manager"
    return future.result().result


def test_a_golf_session_over_dds_is_the_in_process_session_and_bad_input_is_refused(
        ros, launch, tmp_path):
    bag = player_bag(tmp_path / "player_T")
    # lockstep_timeout 2 s: a stalled answer (a loaded machine) must not let the sim free-run
    # mid-stroke, which would make this trial another than the in-process one
    launch.run("lff_sim_bridge", "sim", name="sim", wait_node="sim_bridge",
               params={"robot": "putter", "task": TASK, "lockstep_timeout": 2.0})
    launch.run("lff_learner", "trial_manager", name="trial_manager", wait_node="trial_manager")
    reset = ros.client(ResetSim, "/sim_bridge/reset")
    for parameters, message in (([2.0, 0.1, 0.3], "parameters: expected 2 values (speed, "
                                                 "angle), got 3"),
                                ([9.0, 0.1], "parameters: speed = 9 m/s is outside its range "
                                             "[0.5, 3] m/s")):
        answer = ros.call(reset, ResetSim.Request(parameters=parameters, trial_id=1))
        assert not answer.ok and message in answer.message, answer.message
    answer = ros.call(reset, ResetSim.Request(parameters=[2.0, 0.1], trial_id=1))
    assert answer.ok and "parameters [2, 0.1]" in answer.message

    sender = GoalSender(ros.node, ros.executor, RunSession, "/trial_manager/run_session")
    assert sender.wait_for_server(timeout_sec=30)
    session = dict(task=TASK, method="multidonut", demo_bags=[bag], max_trials=2, seed=2)
    bad = result_of(sender, {**session, "model": "best", "session_dir": str(tmp_path / "bad")})
    assert bad.status == RunSession.Result.STATUS_FAILED
    assert "model must be one of positive, fixed, incremental" in bad.message
    wrong = result_of(sender, {**session, "task": "flipup", "model": "fixed",
                               "session_dir": str(tmp_path / "wrong")})
    assert wrong.status == RunSession.Result.STATUS_FAILED
    assert "method multidonut cannot run task flipup" in wrong.message

    result = result_of(sender, {**session, "model": "fixed",
                                "session_dir": str(tmp_path / "dds")})
    assert result.status in (RunSession.Result.STATUS_SUCCEEDED,
                             RunSession.Result.STATUS_NO_SUCCESS), result.message
    over_dds = SessionDirectory(tmp_path / "dds").completed()
    alone = run_session(TASK, "multidonut", [bag], seed=2, max_trials=2, model="fixed").records
    def trials(records):  # durations: the sim's float time against whole nanoseconds
        return [(r.parameters, r.success, r.failure_mode, r.reward, round(r.duration, 6))
                for r in records]

    assert trials(over_dds) == trials(alone)
    stored = read_attempts_bag(over_dds[0].bag_path).attempts[0].parameters
    np.testing.assert_array_equal(stored.values, over_dds[0].parameters)
    assert (tmp_path / "dds" / "session.png").is_file()
