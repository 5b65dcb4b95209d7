"""Integration-test harness: node processes started by package and executable name, a test-side
rclpy node to talk to them over DDS, and waits by graph discovery (never a fixed sleep).

Fixtures
--------
ros : session-wide :class:`RosHarness` (one rclpy context and node, spun in a thread)
launch : per-test :class:`Launcher`; every process it started is stopped (SIGINT, SIGTERM,
    SIGKILL) when the test ends, and its log is attached to the report when the test fails.
"""
from __future__ import annotations

import signal
import threading
import time
from pathlib import Path
from typing import Any, Callable, Mapping

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile

from lff_common.processes import ManagedProcess, ProcessGroup, ros2_run
from lff_common.ros.calls import PeerError, call, node_identity
from lff_common.ros.goals import GoalSender
from lff_common.ros.startup import spin_in_thread
from lff_msgs.action import RunSession

LOG_TAIL_BYTES = 30_000
_PROCS = pytest.StashKey[list]()


class Collector:
    """Messages received on one subscription, with a wait."""

    def __init__(self) -> None:
        self.messages: list[Any] = []
        self._cond = threading.Condition()

    def __call__(self, msg: Any) -> None:
        with self._cond:
            self.messages.append(msg)
            self._cond.notify_all()

    def wait_for(self, count: int = 1, timeout: float = 10.0,
                 predicate: Callable[[list[Any]], bool] | None = None) -> list[Any]:
        """Wait until ``count`` messages (or ``predicate(messages)``) and return them."""
        test = predicate or (lambda msgs: len(msgs) >= count)
        with self._cond:
            if not self._cond.wait_for(lambda: test(self.messages), timeout):
                raise TimeoutError(f"got {len(self.messages)} messages in {timeout} s")
            return list(self.messages)

    def clear(self) -> None:
        with self._cond:
            self.messages.clear()


class RosHarness:
    """The test process's own node, spun in a background thread."""

    def __init__(self) -> None:
        rclpy.init()
        self.node = Node("lff_test_harness")
        # Single-threaded: rclpy's multi-threaded executor delays callbacks by up to seconds
        # when several subscriptions have messages at once, which stalls a lockstep loop.
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        # rclpy's own spin ends on an entity destroyed by a test while it waits (see spin)
        self._thread = spin_in_thread(self.executor, "lff_test_harness")

    def shutdown(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown()

    @staticmethod
    def wait_until(predicate: Callable[[], bool], timeout: float, what: str,
                   poll: float = 0.05) -> None:
        deadline = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > deadline:
                raise TimeoutError(f"timed out after {timeout} s waiting for {what}")
            time.sleep(poll)

    def node_names(self) -> list[str]:
        return [f"{ns.rstrip('/')}/{name}" for name, ns in
                self.node.get_node_names_and_namespaces()]

    def node_ids(self, name: str) -> set[tuple[int, ...]]:
        """The nodes called ``name`` (e.g. "/learner") in the graph now, each by the GID of its
        /rosout publisher. A node killed in an earlier test can linger in this long-lived
        node's graph, and one stopping can still be listed while its successor starts: tests
        follow a process's own node by its id, never by name alone."""
        return set(node_identity(self.node, name))

    def wait_for_node(self, name: str, timeout: float = 30.0) -> None:
        """Wait until a node called ``name`` (e.g. "/learner") is in the graph."""
        full = name if name.startswith("/") else f"/{name}"
        self.wait_until(lambda: full in self.node_names(), timeout, f"node {full}")

    def client(self, srv_type: Any, name: str, timeout: float = 30.0) -> Any:
        """A service client, returned once the service is discovered."""
        cli = self.node.create_client(srv_type, name)
        if not cli.wait_for_service(timeout_sec=timeout):
            raise TimeoutError(f"service {name} not available after {timeout} s")
        return cli

    def call(self, client: Any, request: Any, timeout: float = 30.0,
             resend_after: float | None = 5.0) -> Any:
        """Call and wait for the first reply (:func:`lff_common.ros.calls.call`).

        ``resend_after`` [s]: send the request again when no reply came by then (doubling);
        None sends it once. Every service here answers in well under 5 s, so a resend only
        repeats a call that was lost; pass None where serving a request twice would matter
        even then. TimeoutError when no reply comes."""
        try:
            return call(client, request, timeout, resend_after=resend_after)
        except PeerError as exc:
            raise TimeoutError(str(exc)) from None

    def subscribe(self, msg_type: Any, topic: str, qos: QoSProfile | int = 10,
                  wait_for_publishers: int = 0, timeout: float = 30.0) -> Collector:
        """Subscribe and collect; optionally wait until ``wait_for_publishers`` are matched."""
        collector = Collector()
        sub = self.node.create_subscription(msg_type, topic, collector, qos)
        collector.subscription = sub  # type: ignore[attr-defined]
        if wait_for_publishers:
            self.wait_until(lambda: sub.get_publisher_count() >= wait_for_publishers, timeout,
                            f"{wait_for_publishers} publisher(s) on {topic}")
        return collector

    def publisher(self, msg_type: Any, topic: str, qos: QoSProfile | int = 10,
                  wait_for_subscribers: int = 0, timeout: float = 30.0) -> Any:
        """A publisher; optionally returned once ``wait_for_subscribers`` are matched."""
        pub = self.node.create_publisher(msg_type, topic, qos)
        if wait_for_subscribers:
            self.wait_until(lambda: pub.get_subscription_count() >= wait_for_subscribers,
                            timeout, f"{wait_for_subscribers} subscriber(s) on {topic}")
        return pub


class Launcher:
    """Starts node processes for one test via ``ros2 run``."""

    def __init__(self, ros: RosHarness, log_dir: Path) -> None:
        self._ros = ros
        self.group = ProcessGroup(log_dir=log_dir)
        # label -> (node name, ids of its node): what kill() waits to see gone
        self._nodes: dict[str, tuple[str, set[tuple[int, ...]]]] = {}

    @property
    def processes(self) -> list[ManagedProcess]:
        return self.group.processes

    def run(self, package: str, executable: str, *, name: str | None = None,
            params: Mapping[str, Any] | None = None, remaps: Mapping[str, str] | None = None,
            wait_node: str | None = None, timeout: float = 30.0,
            extra: tuple[str, ...] = (), params_file: Path | None = None) -> ManagedProcess:
        """Start ``ros2 run package executable`` and wait until ``wait_node`` is discovered."""
        label = name or executable
        before = self._ros.node_ids(wait_node) if wait_node else set()
        proc = self.group.start(label, ros2_run(package, executable, params, remaps,
                                                extra=extra, params_file=params_file))
        if wait_node:
            try:
                self._ros.wait_until(
                    lambda: self._ros.node_ids(wait_node) - before or not proc.running(),
                    timeout, f"node {wait_node}")
                self._nodes[label] = (wait_node, self._ros.node_ids(wait_node) - before)
            except TimeoutError:
                raise TimeoutError(f"node {wait_node} of {label} not discovered in {timeout} s;"
                                   f" log:\n{proc.log_text(LOG_TAIL_BYTES)}")
            if not proc.running():
                raise RuntimeError(f"{label} exited with {proc.poll()}; log:\n"
                                   f"{proc.log_text(LOG_TAIL_BYTES)}")
        return proc

    def kill(self, proc: ManagedProcess, timeout: float = 30.0) -> None:
        """SIGKILL ``proc`` (a crash: nothing flushed) and wait until its node has left the
        graph (Fast DDS: within the 3 s lease of config/fastdds_localhost.xml)."""
        name, ids = self._nodes[proc.name]
        proc.signal_group(signal.SIGKILL)
        proc.popen.wait(10)
        try:
            self._ros.wait_until(lambda: not ids & self._ros.node_ids(name), timeout,
                                 f"{name} of {proc.name} to leave the graph")
        except TimeoutError as exc:
            raise TimeoutError(f"{exc}; nodes now: {sorted(self._ros.node_names())}") from None

    def stop_all(self) -> None:
        self.group.stop_all()


@pytest.fixture(scope="session")
def ros():
    harness = RosHarness()
    yield harness
    harness.shutdown()


@pytest.fixture(autouse=True)
def _release_harness_entities(request):
    """Destroy the subscriptions, publishers and clients a test made on the session's harness
    node. A subscription left behind keeps receiving: one on /joint_states alone takes every
    lockstep state of every later test's sim (thousands a second) on the harness's single
    executor thread, which then answers later tests' calls and messages late or not at all."""
    if "ros" not in request.fixturenames:
        yield
        return
    node = request.getfixturevalue("ros").node
    before = {id(e) for e in (*node.subscriptions, *node.publishers, *node.clients)}
    yield
    for entity in list(node.subscriptions):
        if id(entity) not in before:
            node.destroy_subscription(entity)
    for entity in list(node.publishers):
        if id(entity) not in before:
            node.destroy_publisher(entity)
    for entity in list(node.clients):
        if id(entity) not in before:
            node.destroy_client(entity)


@pytest.fixture
def launch(ros, request, tmp_path):
    launcher = Launcher(ros, tmp_path / "logs")
    request.node.stash[_PROCS] = launcher.processes
    yield launcher
    launcher.stop_all()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.failed:
        for proc in item.stash.get(_PROCS, []):
            report.sections.append(
                (f"log of {proc.name} (exit {proc.poll()})", proc.log_text(LOG_TAIL_BYTES)))


@pytest.fixture(scope="session")
def flipup_demo_bags():
    """The first shipped FlipUp training set: two failed demonstrations (too little, too much
    momentum) by one scripted person."""
    root = Path(__file__).resolve().parent.parent / "bags" / "flipup" / "person01"
    return [str(root / kind) for kind in ("too_little", "too_much")]


class SessionClient:
    """An action client running one RunSession goal, collecting its feedback."""

    def __init__(self, ros):
        self.sender = GoalSender(ros.node, ros.executor, RunSession, "/trial_manager/run_session")
        assert self.sender.wait_for_server(timeout_sec=30)
        self.feedback = []
        self.handle = None

    def send(self, **goal):
        self.handle = self.sender.send(RunSession.Goal(**goal),
                                       feedback_callback=lambda m: self.feedback.append(
                                           m.feedback))
        assert self.handle is not None, "no answer from the trial manager"
        return self.handle

    def result(self, timeout=240):
        return self._wait(self.sender.get_result_async(self.handle), timeout).result

    @staticmethod
    def _wait(future, timeout):
        done = threading.Event()
        future.add_done_callback(lambda _f: done.set())
        assert done.wait(timeout), "no answer from the trial manager"
        return future.result()


@pytest.fixture
def session_client(ros):
    """``session_client()``: a new :class:`SessionClient` of the trial manager's
    ``~/run_session`` on the harness node (one per goal)."""
    return lambda: SessionClient(ros)
