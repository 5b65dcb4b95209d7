"""GoalSender: a goal is answered once and runs once, also when an answer is late or lost."""
import threading

import pytest
from rclpy.action import ActionServer, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.node import Node

from lff_msgs.action import RunSession
from lff_common.ros.goals import GoalSender
from lff_common.ros.spinning import on_executor
from lff_common.ros.startup import spin_in_thread

NAME = "/goal_test/run_session"


class _LosesFirstAnswer:
    """The server's rcl handle, losing the first goal response as Fast DDS does when the
    client's response reader is not matched yet."""

    def __init__(self, handle):
        self._handle, self.lost = handle, 0

    def send_goal_response(self, header, response):
        if self.lost == 0:
            self.lost = 1
            return None
        return self._handle.send_goal_response(header, response)

    def __getattr__(self, name):
        return getattr(self._handle, name)

    def __enter__(self):
        return self._handle.__enter__()

    def __exit__(self, *exc):
        return self._handle.__exit__(*exc)


@pytest.fixture
def server(ros):
    """A RunSession server in its own node and threads (as the trial manager's: a session
    runs while goals are answered) that counts executions."""
    node = Node("goal_test")
    executor = MultiThreadedExecutor(num_threads=3)
    executor.add_node(node)
    runs, release = [], threading.Event()

    def execute(handle):
        runs.append(handle.request.task)
        release.wait(10)
        handle.succeed()
        return RunSession.Result(success=True, trials=len(runs), message="done")

    def on_goal(_goal):
        return GoalResponse.ACCEPT

    action = ActionServer(node, RunSession, NAME, execute_callback=execute,
                          goal_callback=on_goal, callback_group=ReentrantCallbackGroup())
    thread = spin_in_thread(executor)
    yield action, runs, release
    release.set()
    executor.shutdown()
    node.destroy_node()


def _result(sender, handle):
    future = sender.get_result_async(handle)
    done = threading.Event()
    future.add_done_callback(lambda _f: done.set())
    assert done.wait(10)
    return future.result().result


def test_a_goal_is_accepted_runs_once_and_gives_its_result(ros, server):
    _, runs, release = server
    sender = GoalSender(ros.node, ros.executor, RunSession, NAME)
    assert sender.wait_for_server(timeout_sec=10)
    handle = sender.send(RunSession.Goal(task="flipup"), resend_after=0.2)
    assert handle is not None and handle.accepted
    release.set()
    assert _result(sender, handle).message == "done"
    assert runs == ["flipup"]


def test_a_lost_acceptance_is_recovered_from_the_servers_status_without_a_second_run(ros,
                                                                                     server):
    action, runs, release = server
    action._handle = _LosesFirstAnswer(action._handle)
    sender = GoalSender(ros.node, ros.executor, RunSession, NAME)
    assert sender.wait_for_server(timeout_sec=10)
    handle = sender.send(RunSession.Goal(task="basket"), resend_after=0.2)
    assert action._handle.lost == 1
    assert handle is not None and handle.accepted
    release.set()
    assert _result(sender, handle).trials == 1
    assert runs == ["basket"]


def test_no_server_gives_none_after_the_timeout(ros):
    sender = GoalSender(ros.node, ros.executor, RunSession, "/nobody/run_session")
    assert sender.send(RunSession.Goal(), timeout=0.5, resend_after=0.1) is None


def test_the_call_runs_on_the_spinning_thread_and_returns_its_result(ros):
    seen = []

    def call(a, b=0):
        seen.append(threading.current_thread())
        return a + b

    assert on_executor(ros.executor, call, 2, b=3) == 5
    assert seen == [ros._thread]


def test_an_executor_that_does_not_spin_times_out_naming_the_call(ros):
    def send_goal_async():
        return None

    idle = SingleThreadedExecutor()
    try:
        with pytest.raises(TimeoutError, match="did not run send_goal_async in 0.2 s"):
            on_executor(idle, send_goal_async, timeout=0.2)
    finally:
        idle.shutdown()
