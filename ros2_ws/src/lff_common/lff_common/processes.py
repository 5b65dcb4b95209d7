"""Start and stop node processes: the one launcher behind ``make demo`` and the integration tests.

PyPI has no ``launch_ros``; this is the small part of it the project needs. Each process runs in
its own session (process group) with its output captured to a log file, and is stopped politely:
SIGINT (what Ctrl-C sends, so rclpy shuts down cleanly), then SIGTERM, then SIGKILL, each after a
timeout, so no process outlives its owner. ROS-free: it only builds ``ros2 run`` command lines.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path
from typing import IO, Any, Iterable, Mapping, Sequence


def ros_args(params: Mapping[str, Any] | None = None,
             remaps: Mapping[str, str] | None = None,
             log_level: str | None = None, params_file: str | Path | None = None) -> list[str]:
    """``--ros-args`` for a parameter file, parameters (YAML-encoded values), remappings and a
    log level.

    Parameters
    ----------
    params : mapping of parameter name to value (str, int, float, bool or a list of one of those);
        they override the file's
    remaps : mapping of ``from`` to ``to`` names
    log_level : rcutils severity, e.g. ``"debug"``
    params_file : a YAML parameter file (``--params-file``)
    """
    args: list[str] = ["--params-file", str(params_file)] if params_file else []
    for name, value in (params or {}).items():
        # JSON is a subset of YAML, which is what rcl parses after ":=".
        args += ["-p", f"{name}:={json.dumps(value)}"]
    for src, dst in (remaps or {}).items():
        args += ["-r", f"{src}:={dst}"]
    if log_level:
        args += ["--log-level", log_level]
    return ["--ros-args", *args] if args else []


def ros2_run(package: str, executable: str, params: Mapping[str, Any] | None = None,
             remaps: Mapping[str, str] | None = None, log_level: str | None = None,
             extra: Sequence[str] = (), params_file: str | Path | None = None) -> list[str]:
    """The command line ``ros2 run PACKAGE EXECUTABLE [extra] --ros-args ...``."""
    return ["ros2", "run", package, executable, *extra,
            *ros_args(params, remaps, log_level, params_file)]


class ManagedProcess:
    """One child process in its own process group, output appended to ``log_path``.

    Parameters
    ----------
    name : label used in messages and log file names
    argv : command line
    log_path : file receiving stdout and stderr; None lets the output through to ours
    env : environment of the child (default: ours)
    """

    def __init__(self, name: str, argv: Sequence[str], log_path: Path | None = None,
                 env: Mapping[str, str] | None = None) -> None:
        self.name = name
        self.argv = list(argv)
        self.log_path = log_path
        self._env = dict(env) if env is not None else None
        self._log: IO[bytes] | None = None
        self.popen: subprocess.Popen[bytes] | None = None

    def start(self) -> "ManagedProcess":
        if self.log_path is not None:
            self.log_path.parent.mkdir(parents=True, exist_ok=True)
            self._log = open(self.log_path, "ab")
        self.popen = subprocess.Popen(self.argv, env=self._env, stdin=subprocess.DEVNULL,
                                      stdout=self._log, stderr=subprocess.STDOUT,
                                      start_new_session=True)
        return self

    @property
    def pid(self) -> int:
        assert self.popen is not None, "process not started"
        return self.popen.pid

    def poll(self) -> int | None:
        """The exit status, or None while running."""
        return None if self.popen is None else self.popen.poll()

    def running(self) -> bool:
        return self.popen is not None and self.popen.poll() is None

    def signal_group(self, sig: int) -> None:
        """Send ``sig`` to the whole process group (``ros2 run`` and what it started)."""
        if self.popen is None:
            return
        try:
            os.killpg(self.popen.pid, sig)
        except ProcessLookupError:
            pass

    def stop(self, timeouts: tuple[float, float, float] = (10.0, 5.0, 5.0)) -> int | None:
        """SIGINT, then SIGTERM, then SIGKILL, waiting ``timeouts`` seconds after each.

        Returns the exit status (negative: the signal that ended it).
        """
        if self.popen is None:
            return None
        for sig, timeout in zip((signal.SIGINT, signal.SIGTERM, signal.SIGKILL), timeouts):
            if self.popen.poll() is not None:
                break
            self.signal_group(sig)
            try:
                self.popen.wait(timeout)
            except subprocess.TimeoutExpired:
                continue
        # Children that ignored the group signal: nothing of ours may outlive us.
        self.signal_group(signal.SIGKILL)
        if self._log is not None:
            self._log.close()
            self._log = None
        return self.popen.poll()

    def log_text(self, tail_bytes: int | None = None) -> str:
        """What the process printed so far (its last ``tail_bytes`` bytes when given)."""
        if self.log_path is None or not self.log_path.exists():
            return ""
        data = self.log_path.read_bytes()
        if tail_bytes is not None:
            data = data[-tail_bytes:]
        return data.decode(errors="replace")

    def wait_for_output(self, text: str, timeout: float) -> bool:
        """Wait until ``text`` appears in the log (or the process exits); True when it did."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if text in self.log_text():
                return True
            if not self.running():
                return text in self.log_text()
            time.sleep(0.05)
        return False


class ProcessGroup:
    """Processes started together and stopped together, last started first stopped.

    Use as a context manager, so they are stopped on any exit, Ctrl-C included.
    """

    def __init__(self, log_dir: Path | None = None, env: Mapping[str, str] | None = None) -> None:
        self.log_dir = log_dir
        self.env = env
        self.processes: list[ManagedProcess] = []

    def start(self, name: str, argv: Sequence[str]) -> ManagedProcess:
        log = None if self.log_dir is None else self.log_dir / f"{name}.log"
        proc = ManagedProcess(name, argv, log, self.env).start()
        self.processes.append(proc)
        return proc

    def dead(self) -> Iterable[ManagedProcess]:
        """Processes that have exited."""
        return [p for p in self.processes if not p.running()]

    def stop_all(self) -> None:
        for proc in reversed(self.processes):
            proc.stop()

    def __enter__(self) -> "ProcessGroup":
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop_all()
