"""The experiments command: identical tables for 1 and 2 workers, clear errors, Ctrl-C."""
import os
import signal
import subprocess
import time

import pytest

from lff_experiments import registry
from lff_experiments.cli import main, parse_seeds


def test_one_and_two_workers_give_the_same_table_byte_for_byte(run_cli, small, tables,
                                                               tmp_path):
    one = run_cli("run", "selfcheck", "--workers", "1", "--out", "one", *small)
    two = run_cli("run", "selfcheck", "--workers", "2", "--out", "two", *small)
    for done in (one, two):
        assert done.returncode == 0, done.stderr
        assert "9 jobs, 9 run now, 0 already done, 0 failed" in done.stdout
        assert "| dim | jobs |" in done.stdout and "wall time" in done.stdout
        assert "peak resident memory per worker" in done.stdout
        assert "job/s" in done.stderr or "s/job" in done.stderr  # the progress bar
    assert "local process pool, 1 worker;" in one.stdout
    assert "local process pool, 2 workers;" in two.stdout
    assert tables(tmp_path / "one") == tables(tmp_path / "two")
    assert (tmp_path / "two" / "figure.png").read_bytes()[:4] == b"\x89PNG"
    again = run_cli("run", "selfcheck", "--workers", "2", "--out", "two", *small)
    assert again.returncode == 0 and "0 run now, 9 already done" in again.stdout


def test_failed_jobs_make_the_exit_status_non_zero(run_cli, small):
    done = run_cli("run", "selfcheck", "--workers", "2", *small, "--option", "fail=d5-s1")
    assert done.returncode == 1
    assert "FAILED d5-s1 (index 6), params {'dim': 5, 'fail': True" in done.stdout
    assert "fails on purpose" in done.stdout and "failures.json" in done.stdout
    assert "job d5-s1 failed: RuntimeError" in done.stderr
    assert "no table: 1 of 9 jobs have no result" in done.stdout


def test_list_and_show(capsys):
    assert main(["list"]) == 0
    listed = [line.split()[0] for line in capsys.readouterr().out.splitlines() if line.strip()]
    assert listed == registry.names()
    assert "selfcheck" in registry.names()
    assert main(["show", "selfcheck", "--seeds", "2", "--seed", "4", "--option", "dims=3"]) == 0
    out = capsys.readouterr().out
    assert "dims = '3'  (default '2,3,5'" in out and "2 jobs" in out
    assert "0  d3-s1  (0,)  {'dim': 3, 'samples': 200000, 'seed': 1, 'sleep': 0.0}" in out


@pytest.mark.parametrize("argv, message", [
    (["run", "nope"], "unknown experiment 'nope'; known experiments: "
                      + ", ".join(registry.names())),
    (["show", "nope"], "unknown experiment 'nope'"),
    (["run", "selfcheck", "--option", "smaples=3"],
     "experiment 'selfcheck' has no option 'smaples'; its options: dims, fail, samples, sleep"),
    (["run", "selfcheck", "--option", "samples=many"], "option 'samples' must be an int"),
    (["run", "selfcheck", "--option", "samples"], "--option 'samples': expected KEY=VALUE"),
    (["run", "selfcheck", "--option", "sleep=1", "--option", "sleep=2"], "given twice"),
    (["run", "selfcheck", "--seeds", "0"], "N must be >= 1"),
    (["run", "selfcheck", "--seeds", "5-2"], "empty range '5-2'"),
    (["run", "selfcheck", "--seeds", "1,x"], "give N (seeds 1..N) or a list like 1-5,9"),
    (["run", "selfcheck", "--seeds", "1-3,2"], "a seed is listed twice"),
    (["run", "selfcheck", "--seed", "-1"], "non-negative integer"),
    (["run", "selfcheck", "--workers", "0"], "expected a positive integer, got '0'"),
    (["run", "selfcheck", "--workers", "2", "--ray", "auto"], "not allowed with"),
    (["frobnicate"], "invalid choice: 'frobnicate'"),
])
def test_command_line_errors_are_clear(argv, message, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    assert message in capsys.readouterr().err


def test_seed_lists():
    assert parse_seeds("3") == [1, 2, 3]
    assert parse_seeds("0-2,7") == [0, 1, 2, 7]
    assert parse_seeds("5,4") == [5, 4]


def children(pid):
    found = []
    for task in os.listdir(f"/proc/{pid}/task"):
        with open(f"/proc/{pid}/task/{task}/children") as handle:
            found += [int(c) for c in handle.read().split()]
    return found


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as handle:
            return handle.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def is_pool_worker(pid):
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as handle:
            return b"spawn_main" in handle.read()
    except FileNotFoundError:
        return False


def test_ctrl_c_stops_every_worker_and_says_how_to_resume(experiments_command, tmp_path):
    # 12 jobs of 1 s on 2 workers; Ctrl-C once the first result is stored, so both workers
    # are running jobs by then.
    proc = subprocess.Popen([experiments_command, "run", "selfcheck", "--workers", "2",
                             "--seeds", "4", "--option", "sleep=1", "--out", "out"],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True, stdin=subprocess.DEVNULL)
    jobs = tmp_path / "out" / "jobs"
    try:
        deadline = time.monotonic() + 30
        while not list(jobs.glob("*.json")) and time.monotonic() < deadline:
            time.sleep(0.02)
        workers = [c for c in children(proc.pid) if is_pool_worker(c)]
        assert len(workers) == 2, "the pool's two workers are not running"
        os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does
        out, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, err
    finished = len(list(jobs.glob("*.json")))
    assert finished == len(list(jobs.iterdir()))  # and no temporary file left
    assert 1 <= finished < 12
    assert f"interrupted: {finished} of 12 jobs finished" in out
    assert "rerun the same command to resume" in out
    assert not any(alive(w) for w in workers)
