"""A private single-node Ray cluster on 127.0.0.1, for tests, benchmarks and trying ``--ray``.

``LocalRayCluster`` runs ``ray start --head --block`` with its own temporary directory, a free
GCS port, no dashboard, no usage statistics, the node address 127.0.0.1 and a fresh random
authentication token (Ray's token authentication stays on; the token is passed in the
environment, nothing is written to ``~/.ray``). Run drivers with :attr:`env` and connect them
to :attr:`address`. Stopping it sends SIGTERM to that ``ray start`` process alone, which drains
and stops this cluster's processes; ``ray stop`` is never used, since it stops every Ray
cluster of the machine.
"""
from __future__ import annotations

import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .executors import RAY_ENVIRONMENT

#: The line ``ray start`` prints once the head node is up.
READY_LINE = "Ray runtime started"


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class LocalRayCluster:
    """``with LocalRayCluster(num_cpus=2) as cluster:`` a Ray head on 127.0.0.1.

    Parameters
    ----------
    num_cpus : int
        CPUs the cluster offers (jobs run at once).
    start_timeout : float
        Seconds to wait for the head to come up.

    Attributes
    ----------
    address : str
        ``127.0.0.1:<port>``, for ``--ray`` or ``ray.init(address=...)``.
    env : dict
        The environment for drivers of this cluster (holds its token).
    """

    def __init__(self, num_cpus: int = 2, start_timeout: float = 90.0) -> None:
        self.num_cpus = num_cpus
        self.start_timeout = start_timeout
        self.address = ""
        self.env: dict[str, str] = {}
        self._temp_dir: Path | None = None
        self._process: subprocess.Popen | None = None

    def start(self) -> None:
        """Start the head and wait until it is up.

        Raises
        ------
        RuntimeError
            ``ray start`` exited or did not come up in time (with the end of its output).
        """
        # Short: Ray's socket paths live under it and must stay within the 107-byte limit.
        self._temp_dir = Path(tempfile.mkdtemp(prefix="lffray-", dir="/tmp"))
        port = free_port()
        self.env = {**os.environ, **RAY_ENVIRONMENT, "RAY_AUTH_TOKEN": secrets.token_hex(32)}
        self.address = f"127.0.0.1:{port}"
        log = self._temp_dir / "ray-start.log"
        command = [sys.executable, "-c",
                   "import sys; from ray.scripts.scripts import main; sys.exit(main())",
                   "start", "--head", "--block", f"--num-cpus={self.num_cpus}",
                   "--node-ip-address=127.0.0.1", f"--port={port}",
                   "--include-dashboard=false", "--disable-usage-stats",
                   f"--temp-dir={self._temp_dir}"]
        with log.open("wb") as handle:
            self._process = subprocess.Popen(command, env=self.env, stdout=handle,
                                             stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                             start_new_session=True)
        deadline = time.monotonic() + self.start_timeout
        while READY_LINE not in log.read_text(errors="replace"):
            exited = self._process.poll() is not None
            if exited or time.monotonic() > deadline:
                tail = log.read_text(errors="replace")[-3000:]
                self.stop()
                raise RuntimeError(f"ray start {'exited' if exited else 'timed out'} before "
                                   f"the head was up; its output ends:\n{tail}")
            time.sleep(0.1)

    def stop(self, timeout: float = 60.0) -> None:
        """Stop this cluster's processes and remove its temporary directory (idempotent)."""
        process, self._process = self._process, None
        if process is not None:
            if process.poll() is None:
                process.send_signal(signal.SIGTERM)
                try:
                    process.wait(timeout=timeout)
                except subprocess.TimeoutExpired:
                    os.killpg(process.pid, signal.SIGKILL)
                    process.wait()
            try:  # anything of its session still running
                os.killpg(process.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        if self._temp_dir is not None:
            shutil.rmtree(self._temp_dir, ignore_errors=True)
            self._temp_dir = None

    def __enter__(self) -> LocalRayCluster:
        self.start()
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.stop()
