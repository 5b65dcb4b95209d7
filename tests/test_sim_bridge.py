"""The sim bridge node over DDS (`ros2 run lff_sim_bridge sim`), and its stepping policy in-process.

Node tests: every node runs under its own name with its topics under ``/<name>/`` (remapped), so
tests cannot hear each other's nodes. The test drives lockstep itself: it answers a state only
once (by stamp), like one control loop. Expected values come from the robot model (home pose,
joint names) and from the arithmetic of the control period, never from the node's own output
alone. The FlipUp outcome test needs the flipup task (lff_sim_bridge/tasks/).

In-process tests: :class:`SimBridge` with a task defined here, for what needs a task's verdict
or randomness (the outcome's trial id and duration, the seed stream, task changes).
"""
from __future__ import annotations

import logging
import math
import threading
import time

import numpy as np
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import SetBool

from lff_msgs.msg import TrialOutcome
from lff_msgs.srv import ResetSim
from lff_sim_bridge import task as task_module
from lff_sim_bridge.bridge import Phase, SimBridge
from lff_common import interfaces
from lff_common.ros.qos import profile
from lff_common.ros.startup import spin_in_thread
from lff_sim_bridge.config import PARAMETERS
from lff_sim_bridge.robot import load_robot
from lff_sim_bridge.task import Outcome, Task, register_task

PERIOD_NS = 2_000_000  # one control period at the default 500 Hz [ns]
WAM = load_robot("wam")


def stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def stamp_ns_clock(msg: Clock) -> int:
    return msg.clock.sec * 1_000_000_000 + msg.clock.nanosec


class Arrivals:
    """Messages of one subscription with their (monotonic) arrival times, with a wait."""

    def __init__(self) -> None:
        self.items: list[tuple[float, object]] = []
        self._cond = threading.Condition()

    def __call__(self, msg) -> None:
        with self._cond:
            self.items.append((time.monotonic(), msg))
            self._cond.notify_all()

    @property
    def messages(self) -> list:
        with self._cond:
            return [m for _, m in self.items]

    def arrived_since(self, since: float, predicate) -> bool:
        """Whether a message matching ``predicate`` arrived after monotonic time ``since``."""
        with self._cond:
            return any(t > since and predicate(m) for t, m in self.items)

    def wait_for(self, predicate, timeout: float, what: str) -> list:
        """Wait until ``predicate(messages)``; returns the messages."""
        with self._cond:
            ok = self._cond.wait_for(lambda: predicate([m for _, m in self.items]), timeout)
            if not ok:
                raise TimeoutError(f"timed out after {timeout} s waiting for {what} "
                                   f"({len(self.items)} messages)")
            return [m for _, m in self.items]


class SimClient:
    """The test's side of one sim bridge node called ``name``: states, commands, services."""

    def __init__(self, ros, launch, name: str, **params) -> None:
        self.ros, self.name = ros, name
        params = {"robot": "wam", "task": "none", "lockstep_timeout": 1.0,
                  "command_topic": f"/{name}/commands", **params}
        self.proc = launch.run("lff_sim_bridge", "sim", name=name, params=params, remaps={
            "__node": name, "/joint_states": f"/{name}/joint_states",
            "/clock": f"/{name}/clock", interfaces.TRIAL_OUTCOME: f"/{name}/trial_outcome"},
            wait_node=name)
        # The control loop gets a node and a single-threaded executor of its own: with the
        # harness's multi-threaded executor, one of two callbacks ready at once waited up to
        # seconds (until another event), which stalls a lockstep loop.
        self.node = Node(f"{name}_test")
        self._executor = SingleThreadedExecutor()
        self._executor.add_node(self.node)
        self._spinner = spin_in_thread(self._executor)
        self.states = Arrivals()
        sub = self.node.create_subscription(JointState, f"/{name}/joint_states", self.states, 100)
        self.commands = self.node.create_publisher(Float64MultiArray, f"/{name}/commands", 10)
        self.reset_client = ros.client(ResetSim, f"/{name}/reset")
        self.pause_client = ros.client(SetBool, f"/{name}/pause")
        ros.wait_until(lambda: sub.get_publisher_count() >= 1, 30.0, "/joint_states")
        ros.wait_until(lambda: self.commands.get_subscription_count() >= 1, 30.0, "commands")
        self.answered = -1  # the stamp of the last state a command answered [ns]

    def subscribe(self, msg_type, topic: str, qos=100) -> Arrivals:
        """Also collect ``/<name>/<topic>``."""
        arrivals = Arrivals()
        sub = self.node.create_subscription(msg_type, f"/{self.name}/{topic}", arrivals, qos)
        self.ros.wait_until(lambda: sub.get_publisher_count() >= 1, 30.0, topic)
        return arrivals

    def close(self) -> None:
        self._executor.shutdown()
        self._spinner.join()
        self.node.destroy_node()
        self.ros.node.destroy_client(self.reset_client)
        self.ros.node.destroy_client(self.pause_client)

    def latest(self, newer_than: int = -1, timeout: float = 10.0) -> JointState:
        """The newest state once one is stamped later than ``newer_than`` [ns]."""
        msgs = self.states.wait_for(lambda m: m and stamp_ns(m[-1]) > newer_than, timeout,
                                    f"a state after {newer_than} ns")
        return msgs[-1]

    def step(self, command, timeout: float = 10.0) -> JointState:
        """Answer the newest unanswered state with ``command``; returns the next state.

        As any lockstep client must: a sim that publishes the answered state again did not
        hear the command (a best-effort reader not matched yet loses the first one), so the
        command goes again."""
        state = self.latest(self.answered)
        self.answered = stamp_ns(state)
        message = Float64MultiArray(data=[float(v) for v in command])
        deadline = time.monotonic() + timeout
        sent = time.monotonic()
        self.commands.publish(message)
        while True:
            try:
                return self.latest(self.answered, timeout=0.1)
            except TimeoutError:
                if time.monotonic() > deadline:
                    raise
            if self.states.arrived_since(sent, lambda m: stamp_ns(m) == self.answered):
                sent = time.monotonic()
                self.commands.publish(message)

    def run(self, commands) -> list[JointState]:
        return [self.step(c) for c in commands]

    def reset(self, **fields) -> ResetSim.Response:
        return self.ros.call(self.reset_client, ResetSim.Request(**fields))

    def pause(self, paused: bool) -> SetBool.Response:
        return self.ros.call(self.pause_client, SetBool.Request(data=paused))


@pytest.fixture
def sim(ros, launch):
    """``sim(name, **params)`` starts a node and returns its SimClient (closed at the end)."""
    clients = []

    def start(name: str, **params) -> SimClient:
        client = SimClient(ros, launch, name, **params)
        clients.append(client)
        return client

    yield start
    for client in clients:
        client.close()


def positions(states) -> np.ndarray:
    return np.array([s.position for s in states])


# -- the node over DDS --------------------------------------------------------------------------

def test_lockstep_publishes_every_joint_one_period_per_command_and_exits_cleanly(sim):
    node = sim("sim_stamps")
    clock = node.subscribe(Clock, "clock")
    sensor = node.subscribe(JointState, "joint_states", qos_profile_sensor_data)
    first = node.latest()
    assert list(first.name) == list(WAM.joint_names)
    assert len(first.position) == len(first.velocity) == len(first.effort) == 7
    np.testing.assert_array_equal(first.position, WAM.home)  # the start pose is home
    states = node.run([[0.2] * 7] * 25)
    stamps = [stamp_ns(first)] + [stamp_ns(s) for s in states]
    assert np.all(np.diff(stamps) == PERIOD_NS)
    # 0.2 rad/s on every joint for 25 periods (0.05 s): 0.01 rad less the servos' rise
    np.testing.assert_allclose(positions(states)[-1] - WAM.home, 0.01, atol=3e-3)
    clocks = clock.wait_for(lambda m: any(stamp_ns_clock(c) == stamps[-1] for c in m), 10.0,
                            "the last /clock")
    # (the first clocks may precede the writer's discovery of the test's reader)
    assert set(stamps[-20:]) <= {stamp_ns_clock(c) for c in clocks} <= set(stamps)
    # a sensor-data (best effort) subscriber is served too
    sensor.wait_for(lambda m: any(stamp_ns(s) == stamps[-1] for s in m), 10.0, "sensor data")
    assert node.proc.stop() == 0  # SIGINT: a clean exit


def test_two_lockstep_runs_with_one_seed_give_identical_states(sim):
    t = np.arange(120)[:, None] * 0.002
    commands = 0.8 * np.sin(2 * np.pi * 2.0 * t + np.linspace(0, np.pi, 7)[None, :])
    runs = [sim(name, seed=11) for name in ("sim_det_a", "sim_det_b")]
    results = [r.run(commands) for r in runs]
    a, b = results
    np.testing.assert_array_equal(positions(a), positions(b))
    np.testing.assert_array_equal([s.velocity for s in a], [s.velocity for s in b])
    assert [stamp_ns(s) for s in a] == [stamp_ns(s) for s in b]
    assert np.abs(positions(a)[-1] - WAM.home).max() > 0.01  # the runs did move


def test_reset_restores_the_start_and_rejects_bad_input(sim):
    node = sim("sim_reset")
    node.run([[0.5] * 7] * 20)
    before = node.latest()
    reply = node.reset(trial_id=3)
    assert reply.ok, reply.message
    np.testing.assert_array_equal(reply.position, WAM.home)
    after = node.latest(stamp_ns(before))
    assert stamp_ns(after) == stamp_ns(before) + PERIOD_NS  # the clock never goes back
    np.testing.assert_array_equal(after.position, WAM.home)
    assert np.all(np.asarray(after.velocity) == 0.0)

    start = WAM.home + 0.1
    reply = node.reset(initial_position=start.tolist())
    assert reply.ok, reply.message
    np.testing.assert_array_equal(reply.position, start)
    moved = node.latest(stamp_ns(after))
    np.testing.assert_array_equal(moved.position, start)

    for fields, words in [({"task": "no_such_task"}, ["task", "unknown task"]),
                          ({"initial_position": [0.0] * 3}, ["initial_position", "expected 7"]),
                          ({"initial_position": [10.0] * 7}, ["initial_position", "range"])]:
        reply = node.reset(**fields)
        assert not reply.ok
        assert all(w in reply.message for w in words), reply.message
    # refused resets changed nothing: the next period follows on from the last good reset
    state = node.step([0.0] * 7)
    assert stamp_ns(state) == stamp_ns(moved) + PERIOD_NS
    np.testing.assert_allclose(state.position, start, atol=1e-3)


def test_wrong_length_and_nan_commands_are_ignored_and_the_sim_keeps_running(sim):
    node = sim("sim_badcmd")
    last = node.step([0.1] * 7)
    node.commands.publish(Float64MultiArray(data=[0.1] * 3))
    node.commands.publish(Float64MultiArray(data=[0.1] * 6 + [math.nan]))
    node.commands.publish(Float64MultiArray(data=[math.inf] + [0.1] * 6))
    assert node.proc.wait_for_output("expected 7 values", 10.0), node.proc.log_text()
    assert node.proc.wait_for_output("is not finite", 10.0), node.proc.log_text()
    # DDS keeps one publisher's order: the two good commands come after the three bad ones
    node.answered = stamp_ns(last)
    node.commands.publish(Float64MultiArray(data=[0.1] * 7))
    one = node.latest(stamp_ns(last))
    two = node.step([0.1] * 7)
    assert stamp_ns(one) == stamp_ns(last) + PERIOD_NS
    assert stamp_ns(two) == stamp_ns(last) + 2 * PERIOD_NS
    assert np.all(np.isfinite(two.position))
    assert node.proc.running()


def test_pause_stops_stepping_until_resumed(sim):
    node = sim("sim_pause", lockstep_timeout=0.3)
    last = node.step([0.3] * 7)
    count = len(node.states.messages)
    assert node.pause(True).success
    node.commands.publish(Float64MultiArray(data=[0.3] * 7))
    # Paused for a few lockstep timeouts: neither the command nor a free run may step.
    time.sleep(0.8)
    assert node.pause(False).success
    resumed = node.states.wait_for(lambda m: len(m) > count, 10.0, "the resumed state")[count]
    assert stamp_ns(resumed) == stamp_ns(last)  # resuming re-publishes the paused state
    np.testing.assert_array_equal(resumed.position, last.position)
    node.answered = stamp_ns(last) - 1
    assert stamp_ns(node.step([0.0] * 7)) == stamp_ns(last) + PERIOD_NS


def test_waiting_state_is_republished_then_free_run_after_the_lockstep_timeout(sim):
    node = sim("sim_freerun", lockstep_timeout=0.2)
    # before any command: the same start state, again every 0.2 s, without stepping
    waiting = node.states.wait_for(lambda m: len(m) >= 3, 10.0, "three waiting states")
    assert len({stamp_ns(s) for s in waiting}) == 1
    assert all(list(s.position) == list(waiting[0].position) for s in waiting)
    command = [0.5] + [0.0] * 6
    stepped = node.step(command)
    # then no command: after 0.2 s it steps at wall rate, holding the last command
    assert node.proc.wait_for_output("holding the last command", 10.0), node.proc.log_text()
    free = node.states.wait_for(
        lambda m: sum(stamp_ns(s) > stamp_ns(stepped) for s in m) >= 100, 10.0,
        "100 free-run states")
    free = [s for s in free if stamp_ns(s) > stamp_ns(stepped)][:100]
    assert np.all(np.diff([stamp_ns(s) for s in free]) == PERIOD_NS)
    base = positions(free)[:, 0]
    assert np.all(np.diff(base) > 0)
    speed = (base[-1] - base[0]) / (99 * PERIOD_NS * 1e-9)
    assert speed == pytest.approx(0.5, abs=0.05)
    # a command resumes lockstep
    node.answered = -1
    node.step([0.0] * 7)
    assert node.proc.wait_for_output("resuming lockstep", 10.0), node.proc.log_text()


def test_realtime_mode_steps_at_about_wall_rate_and_pauses(sim):
    node = sim("sim_realtime", mode="realtime")
    node.latest()
    node.states.wait_for(lambda m: stamp_ns(m[-1]) - stamp_ns(m[0]) >= 1.0e9, 10.0,
                         "1 s of sim time")
    items = list(node.states.items)
    wall = items[-1][0] - items[0][0]
    sim_time = (stamp_ns(items[-1][1]) - stamp_ns(items[0][1])) * 1e-9
    assert 0.5 < sim_time / wall < 1.2, (sim_time, wall)
    assert node.pause(True).success
    at_pause = stamp_ns(node.states.messages[-1])
    time.sleep(0.5)  # 250 periods at wall rate, were it not paused
    count = len(node.states.messages)
    assert node.pause(False).success
    resumed = node.states.wait_for(lambda m: len(m) > count, 10.0, "the resumed state")[count]
    # a few states may have been in flight at the pause; far fewer than 250
    assert stamp_ns(resumed) - at_pause <= 25 * PERIOD_NS
    node.states.wait_for(lambda m: stamp_ns(m[-1]) > stamp_ns(resumed) + 10 * PERIOD_NS, 10.0,
                         "stepping after the resume")


def test_teach_mode_guide_torque_moves_the_teach_joint_and_the_others_hold(sim, ros):
    elbow = "wam/elbow_pitch_joint"
    node = sim("sim_teach", mode="realtime", teach_joints=[elbow])
    i = WAM.index(elbow)
    held = [k for k in range(7) if k != i]
    # gravity compensated and passive: without a guide the teach joint stays where it is
    unguided = node.states.wait_for(lambda m: len(m) >= 100, 10.0, "100 states")
    drift = np.abs(positions(unguided) - WAM.home).max(axis=0)
    assert drift[i] < 1e-3, drift
    guide = ros.publisher(JointState, f"/{node.name}/guide", 10, wait_for_subscribers=1)
    push = JointState(name=[elbow, "wam/base_yaw_joint"], effort=[3.0, 1.0])
    # A hand pushes as a stream (the demonstrator's guide stream does too): a single message
    # can be lost while the sim has not yet discovered this publisher.
    deadline = time.monotonic() + 20.0
    while not node.states.messages[-1].position[i] > WAM.home[i] + 0.1:
        assert time.monotonic() < deadline, "the elbow did not move 0.1 rad in 20 s"
        guide.publish(push)
        node.states.wait_for(lambda m, n=len(node.states.messages): len(m) > n + 10, 5.0,
                             "10 more states")
    moved = node.states.messages
    np.testing.assert_allclose(positions(moved)[:, held], np.tile(WAM.home[held],
                                                                    (len(moved), 1)), atol=5e-3)
    assert node.proc.wait_for_output("not teach joints", 10.0), node.proc.log_text()
    ros.node.destroy_publisher(guide)


@pytest.mark.parametrize("params, words", [
    ({"mode": "fast"}, ["mode", "lockstep, realtime"]),
    ({"rate": 300.0}, ["rate", "whole number of timesteps"]),
    ({"controlled_joints": ["wam/no_joint"]}, ["controlled_joints", "wam/base_yaw_joint"]),
    ({"initial_position": [0.0, 0.0]}, ["initial_position", "expected 7 values"]),
])
def test_invalid_parameters_stop_the_node_with_a_reason(launch, params, words):
    proc = launch.run("lff_sim_bridge", "sim", name="sim_bad_params",
                      params={"task": "none", **params})
    assert proc.popen.wait(30.0) != 0
    log = proc.log_text()
    assert "cannot start" in log and all(w in log for w in words), log


def test_flipup_trial_outcome_is_published_once_with_label_source_auto(sim):
    node = sim("sim_outcome", task="flipup")
    outcomes = node.subscribe(TrialOutcome, "trial_outcome", profile(interfaces.OUTCOME_QOS))
    before = node.latest()
    reply = node.reset(trial_id=5, seed=3)
    assert reply.ok, reply.message
    start = node.latest(stamp_ns(before))
    while not outcomes.messages:
        node.step([0.0] * len(reply.position))
        assert stamp_ns(node.latest()) - stamp_ns(start) < 120e9, "no verdict in 120 s"
    node.run([[0.0] * len(reply.position)] * 20)
    (outcome,) = outcomes.messages  # once per trial
    assert outcome.label_source == "auto"
    assert (outcome.trial_id, outcome.task, outcome.robot) == (5, "flipup", "wam")
    assert outcome.grade == 0 and outcome.bag_path == ""
    assert outcome.success == (outcome.failure_mode == "")
    duration = outcome.duration.sec * 1_000_000_000 + outcome.duration.nanosec
    assert duration == stamp_ns(outcome) - stamp_ns(start)
    assert stamp_ns(outcome) in {stamp_ns(s) for s in node.states.messages}


# -- SimBridge in-process, with a task ---------------------------------------------------------

class TimerTask(Task):
    """Ends after a number of control periods drawn at each reset (so seeds show in the end
    time); fails with "too_late" after an odd count, succeeds after an even one."""

    name = "test_bridge_timer"
    robot = "wam"
    scene = "wam.xml"
    controlled_joints = ("wam/base_yaw_joint", "wam/elbow_pitch_joint")
    timeout = 10.0

    def reset(self, model, data, rng):
        self.periods = int(rng.integers(3, 400))
        self.count = 0

    def update(self, model, data):
        self.count += 1
        if self.count < self.periods:
            return None
        odd = self.periods % 2 == 1
        return Outcome(success=not odd, failure_mode="too_late" if odd else "",
                       reward=0.0 if odd else 1.0, time=data.time)


class OtherTimerTask(TimerTask):
    name = "test_bridge_other"
    controlled_joints = ("wam/shoulder_pitch_joint",)


@pytest.fixture
def bridge(monkeypatch):
    """``bridge(**params)``: a started SimBridge with the test tasks; records what it publishes."""
    # Import the task modules first: registered into the copy, they would vanish with it.
    task_module.task_names()
    monkeypatch.setattr(task_module, "_REGISTRY", dict(task_module._REGISTRY))
    register_task(TimerTask)
    register_task(OtherTimerTask)
    made = []

    def make(**params) -> SimBridge:
        states, ends = [], []
        b = SimBridge(PARAMETERS.config({"task": TimerTask.name,
                                                 "lockstep_timeout": 30.0, **params}),
                      lambda stamp, s: states.append((stamp, s.position.copy())), ends.append,
                      logging.getLogger("test_bridge"))
        b.states, b.ends = states, ends
        made.append(b)
        b.start()
        return b

    yield make
    for b in made:
        b.stop()


def _run_until_end(b: SimBridge, limit: int = 1000) -> int:
    """Zero commands until the trial ends; the number of periods it took."""
    for k in range(1, limit + 1):
        b.command([0.0] * len(b.controlled_joints))
        if b.ends:
            return k
    raise AssertionError("no trial end")


def test_bridge_publishes_one_trial_end_with_its_id_and_duration(bridge):
    b = bridge(seed=4)
    b.reset("", None, [], 9)  # continues the stream: the task's second draw
    expected = _second_draw(4)
    assert _run_until_end(b) == expected
    for _ in range(5):
        b.command([0.0, 0.0])
    (end,) = b.ends
    assert (end.trial_id, end.task, end.robot) == (9, TimerTask.name, "wam")
    assert end.outcome.time == pytest.approx(expected * 0.002)
    assert end.stamp_ns == b.states[-6][0]  # the state of the deciding period
    assert end.outcome.success == (expected % 2 == 0)


def _second_draw(seed: int) -> int:
    rng = np.random.default_rng(seed)
    rng.integers(3, 400)
    return int(rng.integers(3, 400))


def test_bridge_seed_stream_reseeds_continues_and_survives_refused_resets(bridge):
    b = bridge(seed=21)
    first = _run_until_end(b)
    assert first == int(np.random.default_rng(21).integers(3, 400))
    # a refused task change (bad start position) must not advance the stream
    with pytest.raises(ValueError, match="initial_position"):
        b.reset(OtherTimerTask.name, None, [0.0, 0.0], 1)
    assert b.controlled_joints == TimerTask.controlled_joints
    b.ends.clear()
    b.reset("", None, [], 2)
    assert _run_until_end(b) == _second_draw(21)
    b.ends.clear()
    b.reset("", 21, [], 3)  # reseeding repeats the start-up trial
    assert _run_until_end(b) == first


def test_bridge_task_change_reloads_the_scene_and_its_controlled_joints(bridge):
    b = bridge()
    b.reset(OtherTimerTask.name, 5, [0.3], 1)
    assert b.task_name == OtherTimerTask.name
    assert b.controlled_joints == OtherTimerTask.controlled_joints
    assert b.phase is Phase.WAITING
    stamp, position = b.states[-1]
    assert position[WAM.index("wam/shoulder_pitch_joint")] == 0.3
    b.command([0.0])
    assert b.states[-1][0] == stamp + PERIOD_NS
    with pytest.raises(ValueError, match="task: unknown task"):
        b.reset("no_such_task", 0, [], 2)


@pytest.mark.parametrize("robot, task", [("ur5", "(none)"), ("nao", "nao_basket"),
                                         ("wam", "flipup")])
def test_the_default_task_follows_the_robot(ros, launch, robot, task):
    # -p robot:=ur5 alone used to fail ("'flipup' is a task for 'wam'")
    name = f"sim_default_{robot}"
    proc = launch.run("lff_sim_bridge", "sim", name=name, params={"robot": robot},
                      remaps={"__node": name, "/joint_states": f"/{name}/joint_states",
                              "/clock": f"/{name}/clock"}, wait_node=name)
    assert proc.wait_for_output(f"{robot} with task {task}", 20.0), proc.log_text()
