"""Work in a child process: results and exceptions come back, a dead worker is replaced."""
import os
import signal

import pytest

from lff_common.worker import NICENESS, Worker, WorkerError


def niceness_and_square(x):
    return os.nice(0), x * x


def refuse(x):
    raise ValueError(f"x must be positive, got {x}")


def die(_x):
    os.kill(os.getpid(), signal.SIGKILL)


def test_the_work_runs_in_a_niced_child_and_its_errors_come_back():
    worker = Worker()
    try:
        niceness, square = worker.run(niceness_and_square, 7)
        assert square == 49 and niceness >= os.nice(0) + NICENESS - 1
        with pytest.raises(ValueError, match="x must be positive, got -1"):
            worker.run(refuse, -1)
        with pytest.raises(WorkerError, match="died"):
            worker.run(die, 0)
        assert worker.run(niceness_and_square, 3)[1] == 9  # a new worker took over
    finally:
        worker.close()
