"""The learner node over DDS, started through `ros2 run`: fit from bags, queries that equal the
library's, streaming, updates, checkpoints and resume, and every bad input of the issue."""
import math
import os
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from lff_msgs.msg import ModelStatus, TrialSummary
from lff_msgs.srv import FitModel, QueryVelocity, UpdateModel
from lff_learner.dataset import build_dataset
from lff_learner.demos import load_trajectories
from lff_learner.model import fit_model
from lff_common import interfaces
from lff_common.ros.qos import profile
from lff_common.bags import DemoInfoData, JointStates, write_demo_bag

JOINTS = ["arm/shoulder", "arm/elbow"]
FIT = dict(k_min=1, k_max=3, restarts=2, seed=7)
# first_step "mean": the first answer of a trajectory is deterministic, so the node's numbers
# can be compared with the library's without reproducing its seed streams.
# The test arm has no model file: its velocity limits are given, high enough that no answer
# here is bounded (the tests of the limits set their own).
PARAMS = dict(first_step="mean", k_min=1, k_max=3, restarts=2, seed=7,
              velocity_limits=[10.0, 10.0])


def minimum_jerk(duration, amplitude, rate=500.0, rest=0.2):
    """A rest-move-rest profile like a kinesthetic demonstration [s], [rad]."""
    t = np.arange(0.0, duration + 2 * rest, 1.0 / rate)
    s = np.clip((t - rest) / duration, 0.0, 1.0)
    return t, amplitude * (10 * s**3 - 15 * s**4 + 6 * s**5)


def write_demo(path, duration, amplitude, failure_mode, extra_joint=True):
    t, q = minimum_jerk(duration, amplitude)
    positions = np.column_stack([q, 0.5 * q + 0.1 * np.sin(3 * q)])
    names = list(JOINTS)
    if extra_joint:  # bags hold other joints too; the learner picks its own
        names.append("arm/wrist")
        positions = np.column_stack([positions, np.zeros_like(q)])
    info = DemoInfoData(task="test", robot="arm", joints=tuple(JOINTS), labelled=True,
                        success=False, failure_mode=failure_mode, reward=0.4,
                        demonstrator="test", kind="kinesthetic")
    return write_demo_bag(path, JointStates(names, t, positions), info)


@pytest.fixture(scope="module")
def demo_bags(tmp_path_factory):
    root = tmp_path_factory.mktemp("demos")
    return [str(write_demo(root / "slow", 1.2, 1.0, "too_little")),
            str(write_demo(root / "fast", 0.8, 1.3, "too_much"))]


def library_model(demo_bags, method="dmm"):
    demos, joints = load_trajectories(demo_bags, JOINTS)
    return fit_model(build_dataset(demos), joints, method, k_range=range(1, 4), n_init=2,
                     random_state=7, first_step="mean")


def start_learner(launch, ros, model_dir, **params):
    process = launch.run("lff_learner", "learner", wait_node="learner",
                         params={**PARAMS, "model_dir": str(model_dir), **params})
    return {
        "process": process,
        "fit": ros.client(FitModel, "/learner/fit"),
        "query": ros.client(QueryVelocity, "/learner/query_velocity"),
        "start": ros.client(Trigger, "/learner/start_trial"),
        "stop": ros.client(Trigger, "/learner/stop_trial"),
        "update": ros.client(UpdateModel, "/learner/update"),
    }


def fit(ros, srv, bags, **kw):
    return ros.call(srv["fit"], FitModel.Request(bag_paths=bags, **{**FIT, **kw}))


def query(ros, srv, position, previous=()):
    return ros.call(srv["query"], QueryVelocity.Request(position=list(position),
                                                        previous=list(previous)))


def scheduling(pid):
    """(thread id: (policy, priority)) of process ``pid``'s threads, and the same for the
    threads of its child processes (the fit's worker)."""
    def policies(process):
        out = {}
        for tid in map(int, os.listdir(f"/proc/{process}/task")):
            try:
                out[tid] = (os.sched_getscheduler(tid), os.sched_getparam(tid).sched_priority)
            except ProcessLookupError:  # ended meanwhile
                pass
        return out
    threads, workers = policies(pid), {}
    for tid in threads:  # each thread lists the children it started
        for child in Path(f"/proc/{pid}/task/{tid}/children").read_text().split():
            workers.update(policies(int(child)))
    return threads, workers


def stream_endpoints(ros):
    """The learner's stream seen from outside: its commands, its trial summaries and a
    /joint_states publisher, each matched with the learner."""
    commands = ros.subscribe(Float64MultiArray, "/velocity_controller/commands",
                             qos_profile_sensor_data, wait_for_publishers=1)
    summaries = ros.subscribe(TrialSummary, "/learner/trial_summary", profile(interfaces.STATUS_QOS))
    states = ros.publisher(JointState, "/joint_states", qos_profile_sensor_data,
                           wait_for_subscribers=1)
    return commands, summaries, states


def test_query_before_fit_says_no_model(ros, launch, tmp_path):
    srv = start_learner(launch, ros, tmp_path / "models")
    status = ros.subscribe(ModelStatus, "/learner/status", profile(interfaces.STATUS_QOS), wait_for_publishers=1)
    reply = query(ros, srv, [0.1, 0.2])
    assert not reply.ok and "no model" in reply.message
    # transient local: a late subscriber still gets the not-fitted status
    assert not status.wait_for(1)[0].fitted


def test_fit_and_query_match_the_library(ros, launch, tmp_path, demo_bags):
    srv = start_learner(launch, ros, tmp_path / "models")
    reply = fit(ros, srv, demo_bags, joints=JOINTS)
    assert reply.ok, reply.message
    model = library_model(demo_bags)
    assert reply.status.fitted and reply.status.method == "dmm"
    assert list(reply.status.joints) == JOINTS
    assert reply.status.n_components == model.n_components
    assert reply.status.n_points == model.n_points
    assert math.isclose(reply.status.bic, model.bic, rel_tol=1e-9)
    assert math.isclose(reply.status.max_trial_duration, model.max_rollout_duration)
    assert list(reply.status.merged_bags) == demo_bags
    assert Path(reply.status.checkpoint).is_file()
    for state in ([0.05, 0.03], [0.5, 0.3], [1.0, 0.52]):
        got = query(ros, srv, state)
        assert got.ok, got.message
        velocity, info = model.policy().velocity(np.array(state))
        np.testing.assert_allclose(got.velocity, velocity, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(got.mean_velocity, info.mean_velocity, rtol=1e-12)
        assert math.isclose(got.exploration, info.exploration, rel_tol=1e-12)


def test_joints_default_to_the_bags_demo_info_and_fit_at_start_up(ros, launch, tmp_path,
                                                                  demo_bags):
    status = ros.subscribe(ModelStatus, "/learner/status", profile(interfaces.STATUS_QOS))
    start_learner(launch, ros, tmp_path / "models", demo_bags=demo_bags, method="balanced")
    msg = status.wait_for(predicate=lambda m: any(s.fitted for s in m), timeout=30)[-1]
    assert msg.method == "balanced" and list(msg.joints) == JOINTS
    assert msg.n_components == library_model(demo_bags, "balanced").n_components


def test_streaming_one_command_per_state_in_joint_order(ros, launch, tmp_path, demo_bags):
    # stream_priority: the stream thread under SCHED_FIFO where allowed, else a warning saying
    # why; the stream is the same either way
    srv = start_learner(launch, ros, tmp_path / "models", stream_priority=10)
    assert srv["process"].wait_for_output("stream thread:", timeout=10)
    log = srv["process"].log_text()
    assert "stream thread: SCHED_FIFO priority 10" in log or "not set" in log, log
    assert fit(ros, srv, demo_bags).ok
    threads, worker = scheduling(srv["process"].pid)
    assert worker and all(p == (os.SCHED_OTHER, 0) for p in worker.values()), worker
    main = threads.pop(srv["process"].pid)
    if "not set" in log:
        assert main == (os.SCHED_OTHER, 0)
    else:
        # the stream's thread and the middleware's at the priority; the services' at normal
        raised = {t for t, p in threads.items() if p == (os.SCHED_FIFO, 10)}
        assert main == (os.SCHED_FIFO, 10) and raised, threads
        assert any(p == (os.SCHED_OTHER, 0) for p in threads.values()), threads
    commands, summaries, states = stream_endpoints(ros)
    policy = library_model(demo_bags).policy()
    assert ros.call(srv["start"], Trigger.Request()).success
    previous, positions = None, np.linspace([0.02, 0.01], [1.0, 0.5], 25)
    for i, (a, b) in enumerate(positions):
        # names in another order, plus a joint the learner does not use
        msg = JointState(name=["arm/wrist", "arm/elbow", "arm/shoulder"],
                         position=[9.0, float(b), float(a)])
        msg.header.stamp.nanosec = 2_000_000 * i
        states.publish(msg)
        got = commands.wait_for(i + 1)[i]
        expected, _ = policy.velocity(np.array([a, b]), previous)
        previous = expected
        np.testing.assert_allclose(got.data, expected, rtol=1e-9, atol=1e-12)
    # a state missing one of the joints: no command, and a warning naming the joint. The
    # stream is best effort, so the state is sent again until the learner has logged it.
    incomplete, sent = JointState(name=["arm/shoulder"], position=[0.3]), 0
    while sent < 20 and not srv["process"].wait_for_output("skipped so far", timeout=0.5):
        states.publish(incomplete)
        sent += 1
    assert "joint state without arm/elbow" in srv["process"].log_text()
    stop = ros.call(srv["stop"], Trigger.Request())
    assert stop.success, stop.message
    final = commands.wait_for(len(positions) + 1)
    assert list(final[-1].data) == [0.0, 0.0]  # stopping leaves the robot still
    assert len(final) == len(positions) + 1
    summary = summaries.wait_for(1)[-1]
    assert summary.commands == len(positions) and 1 <= summary.skipped_states <= sent
    assert math.isclose(summary.duration, 0.002 * (len(positions) - 1), rel_tol=1e-6)
    # states outside a trial get no command
    states.publish(JointState(name=JOINTS, position=[0.5, 0.25]))
    assert not ros.call(srv["stop"], Trigger.Request()).success


@pytest.mark.parametrize("auto_stop", [True, False])
def test_the_stream_ends_itself_at_1_5_x_the_longest_demonstration_unless_told_not_to(
        ros, launch, tmp_path, demo_bags, auto_stop):
    srv = start_learner(launch, ros, tmp_path / "models", auto_stop=auto_stop)
    assert fit(ros, srv, demo_bags).ok
    commands, summaries, states = stream_endpoints(ros)
    assert ros.call(srv["start"], Trigger.Request()).success
    # the cap is 1.5 x the longest demonstration's motion (1.09 s, rest trimmed): 1.64 s of
    # state stamps; the state at 2 s gets its command and the stream's closing zero
    expected = (1, 2, 4, 4) if auto_stop else (1, 2, 3, 4)
    for i, sec in enumerate((0, 1, 2, 3)):
        msg = JointState(name=JOINTS, position=[0.3 + 0.01 * i, 0.15])
        msg.header.stamp.sec = sec
        states.publish(msg)
        commands.wait_for(expected[i])
    if auto_stop:
        summary = summaries.wait_for(1)[-1]
        assert "1.5 x the longest demonstration" in summary.stop_reason
        assert summary.commands == 3  # the states at 0, 1 and 2 s; none after the end
        assert "1.64 s passed" in summary.stop_reason
        got = commands.messages
        assert len(got) == 4 and list(got[2].data) != [0.0, 0.0]
        assert list(got[3].data) == [0.0, 0.0]
        stop = ros.call(srv["stop"], Trigger.Request())
        assert stop.success and "1.5 x" in stop.message  # the summary that ended it
    else:
        assert len(commands.messages) == 4 and not summaries.messages
        stop = ros.call(srv["stop"], Trigger.Request())
        assert stop.success
        assert summaries.wait_for(1)[-1].commands == 4
        assert "stop_trial" in summaries.messages[-1].stop_reason


def test_update_changes_the_model_and_checkpoint_resumes(ros, launch, tmp_path, demo_bags):
    model_dir = tmp_path / "models"
    srv = start_learner(launch, ros, model_dir)
    fitted = fit(ros, srv, demo_bags)
    assert fitted.ok
    before = query(ros, srv, [0.5, 0.3])
    t, q = minimum_jerk(1.0, 1.15)
    trial = np.column_stack([q, 0.5 * q + 0.1 * np.sin(3 * q)])
    reply = ros.call(srv["update"], UpdateModel.Request(
        positions=trial.ravel().tolist(), n_joints=2, dt=0.002, success=False,
        reward=float("nan"), failure_mode="too_little"))
    assert reply.ok, reply.message
    assert reply.status.n_updates == 1
    assert reply.status.log_likelihood != fitted.status.log_likelihood
    assert len(reply.status.merged_bags) == 3
    after = query(ros, srv, [0.5, 0.3])
    assert after.velocity.tolist() != before.velocity.tolist()
    # an update with another joint count is refused and changes nothing
    bad = ros.call(srv["update"], UpdateModel.Request(positions=[0.0, 0.1, 0.2], n_joints=3,
                                                      dt=0.002, reward=float("nan")))
    assert not bad.ok and "n_joints must be 2" in bad.message and "arm/elbow" in bad.message
    assert bad.status.n_updates == 1

    # A crash (SIGKILL, nothing flushed) loses nothing that was acknowledged.
    launch.kill(launch.processes[-1])
    status = ros.subscribe(ModelStatus, "/learner/status", profile(interfaces.STATUS_QOS))
    srv = start_learner(launch, ros, model_dir)
    resumed = status.wait_for(predicate=lambda m: any(s.fitted for s in m), timeout=30)[-1]
    assert "resumed" in resumed.message
    assert resumed.n_updates == 1 and resumed.checkpoint == reply.status.checkpoint
    again = query(ros, srv, [0.5, 0.3])
    assert again.velocity.tolist() == after.velocity.tolist()
    assert "resumed" in launch.processes[-1].log_text()


def corrupt_bag(tmp_path, demo_bags):
    import shutil
    bad = tmp_path / "corrupt"
    shutil.copytree(demo_bags[0], bad)
    mcap = next(bad.glob("*.mcap"))
    data = mcap.read_bytes()
    mcap.write_bytes(data[: len(data) // 2])
    return bad


def test_bad_input_gets_clear_errors_and_keeps_the_model(ros, launch, tmp_path, demo_bags):
    srv = start_learner(launch, ros, tmp_path / "models")
    assert fit(ros, srv, demo_bags).ok
    good = query(ros, srv, [0.5, 0.3])

    nan = query(ros, srv, [float("nan"), 0.3])
    assert not nan.ok and "finite" in nan.message
    inf = query(ros, srv, [0.5, float("inf")])
    assert not inf.ok and "finite" in inf.message
    short = query(ros, srv, [0.5])
    assert not short.ok and "2 values" in short.message and "arm/shoulder, arm/elbow" in short.message

    empty_dir = tmp_path / "empty"
    empty_dir.mkdir()
    cases = {
        str(tmp_path / "missing"): "does not exist",
        str(empty_dir): "metadata.yaml",
        str(corrupt_bag(tmp_path, demo_bags)): "corrupt",
    }
    for path, reason in cases.items():
        reply = fit(ros, srv, [demo_bags[0], path])
        assert not reply.ok
        assert path in reply.message and reason in reply.message, reply.message
        assert reply.status.fitted  # the last good model stays
    no_joint = fit(ros, srv, demo_bags, joints=["arm/shoulder", "arm/knee"])
    assert not no_joint.ok and "arm/knee" in no_joint.message and demo_bags[0] in no_joint.message
    assert not fit(ros, srv, []).ok

    assert query(ros, srv, [0.5, 0.3]).velocity.tolist() == good.velocity.tolist()
    assert launch.processes[-1].running()


# -- nothing a peer sends can kill the learner or make it exceed the robot's limits ------------

@pytest.mark.parametrize("method", ["dmm", "balanced", "mean"])
def test_positions_far_from_the_demonstrations_are_refused_not_answered(ros, launch, tmp_path,
                                                                       demo_bags, method):
    srv = start_learner(launch, ros, tmp_path / "models", method=method)
    assert fit(ros, srv, demo_bags, method=method).ok
    for position in ([1e308, 0.3], [-1e200, 0.3], [10.0, 0.3], [0.5, 1e6]):
        reply = query(ros, srv, position)
        assert not reply.ok and reply.message.startswith("left_region"), reply.message
    assert query(ros, srv, [0.5, 0.3]).ok  # and it still serves
    # in a trial's stream a state like that ends the trial, with a zero command
    commands, summaries, states = stream_endpoints(ros)
    assert ros.call(srv["start"], Trigger.Request()).success
    for i, position in enumerate(([0.5, 0.3], [1e200, 0.3], [0.5, 0.3])):
        msg = JointState(name=JOINTS, position=position)
        msg.header.stamp.nanosec = 2_000_000 * (i + 1)
        states.publish(msg)
    summary = summaries.wait_for(1)[-1]
    assert summary.stop_reason.startswith("left_region") and summary.commands == 1
    assert list(commands.wait_for(2)[-1].data) == [0.0, 0.0]
    assert launch.processes[-1].running()


def test_commands_stay_within_the_velocity_limits(ros, launch, tmp_path, demo_bags):
    srv = start_learner(launch, ros, tmp_path / "models", velocity_limits=[0.4, 0.2])
    assert fit(ros, srv, demo_bags).ok
    commands, summaries, states = stream_endpoints(ros)
    assert ros.call(srv["start"], Trigger.Request()).success
    positions = np.linspace([0.05, 0.02], [1.0, 0.5], 30)
    for i, position in enumerate(positions):
        msg = JointState(name=JOINTS, position=position.tolist())
        msg.header.stamp.nanosec = 2_000_000 * (i + 1)
        states.publish(msg)
        commands.wait_for(i + 1)
    assert ros.call(srv["stop"], Trigger.Request()).success
    sent = np.array([m.data for m in commands.wait_for(len(positions) + 1)])
    assert (np.abs(sent[:, 0]) <= 0.4 + 1e-12).all() and (np.abs(sent[:, 1]) <= 0.2 + 1e-12).all()
    summary = summaries.wait_for(1)[-1]
    assert summary.peak_limit_fraction > 1.0 and summary.bounded_commands > 0
    one = query(ros, srv, [0.5, 0.3])
    assert one.ok and abs(one.velocity[0]) <= 0.4 + 1e-12 and abs(one.velocity[1]) <= 0.2 + 1e-12


@pytest.mark.parametrize("fields, words", [
    (dict(k_max=2 ** 32 - 1), "k_max must be <= 20"),
    (dict(restarts=100), "restarts must be <= 20"),
    (dict(k_min=5, k_max=3), "k_min <= k_max"),
])
def test_fit_requests_beyond_the_documented_bounds_are_refused(ros, launch, tmp_path,
                                                               demo_bags, fields, words):
    srv = start_learner(launch, ros, tmp_path / "models")
    reply = fit(ros, srv, demo_bags, **fields)
    assert not reply.ok and words in reply.message, reply.message
    assert reply.result == FitModel.Response.RESULT_REFUSED
    assert launch.processes[-1].running()


def test_a_long_fit_stalls_neither_the_stream_nor_queries(ros, launch, tmp_path, demo_bags):
    srv = start_learner(launch, ros, tmp_path / "models")
    assert fit(ros, srv, demo_bags).ok
    commands, summaries, states = stream_endpoints(ros)
    long_fit = {}
    worker = threading.Thread(target=lambda: long_fit.update(reply=fit(
        ros, srv, demo_bags, k_min=18, k_max=20, restarts=20)), daemon=True)
    worker.start()
    time.sleep(0.5)  # let the fit get going (the assertions below do not depend on it)
    assert ros.call(srv["start"], Trigger.Request()).success
    delays = []
    for i in range(40):
        msg = JointState(name=JOINTS, position=[0.3 + 0.01 * i, 0.15])
        msg.header.stamp.nanosec = 2_000_000 * (i + 1)
        sent = time.monotonic()
        states.publish(msg)
        commands.wait_for(i + 1, timeout=10.0)
        delays.append(time.monotonic() - sent)
    t0 = time.monotonic()
    assert query(ros, srv, [0.5, 0.3]).ok
    query_time = time.monotonic() - t0
    assert ros.call(srv["stop"], Trigger.Request()).success
    # the fit (seconds of EM) was still running through all of it
    still_fitting = worker.is_alive()
    worker.join(120)
    assert still_fitting and long_fit["reply"].ok, long_fit
    # a single-threaded learner answered none of it before the fit had finished
    assert max(delays) < 1.0 and query_time < 1.0, (max(delays), query_time)


def test_queries_of_two_callers_do_not_share_a_warm_start(ros, launch, tmp_path, demo_bags):
    srv = start_learner(launch, ros, tmp_path / "models", first_step="random")
    assert fit(ros, srv, demo_bags).ok
    path = np.linspace([0.1, 0.05], [0.9, 0.45], 12)

    def walk(interleave=None):
        previous, answers = [], []
        for k, position in enumerate(path):
            if interleave is not None:  # another caller's query in between
                interleave(k)
            reply = query(ros, srv, position, previous)
            assert reply.ok, reply.message
            previous = list(reply.velocity)
            answers.append(previous)
        return np.array(answers)

    alone = walk()
    other = query(ros, srv, [0.7, 0.4])
    beside = walk(lambda k: query(ros, srv, [0.7 - 0.02 * k, 0.4], list(other.velocity)))
    np.testing.assert_array_equal(alone, beside)


def test_a_state_clock_going_back_ends_the_stream(ros, launch, tmp_path, demo_bags):
    # a sim restarted mid-trial starts its clock at zero: its states are not this trial's, and
    # the stream must not drive the new sim through a ghost trial
    srv = start_learner(launch, ros, tmp_path / "models")
    assert fit(ros, srv, demo_bags).ok
    commands, summaries, states = stream_endpoints(ros)
    assert ros.call(srv["start"], Trigger.Request()).success
    for i, (sec, nanosec) in enumerate(((10, 0), (10, 2_000_000), (0, 2_000_000))):
        msg = JointState(name=JOINTS, position=[0.3 + 0.01 * i, 0.15])
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        states.publish(msg)
    summary = summaries.wait_for(1)[-1]
    assert "clock went back" in summary.stop_reason and summary.commands == 2
    assert list(commands.wait_for(3)[-1].data) == [0.0, 0.0]
