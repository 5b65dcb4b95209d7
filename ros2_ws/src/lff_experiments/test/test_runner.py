"""The runner on the local pool: resume, failures, atomic result files."""
import json
import os
import threading

import pytest

from lff_experiments.executors import LocalPool, execute
from lff_experiments.runner import run_experiment
from lff_experiments.seeding import job_seed
from lff_experiments.selfcheck import EXPERIMENT as SELFCHECK
from lff_experiments.store import ResultStore

SEEDS = [1, 2, 3]


def run(out, workers=2, seed=0, **given):
    options = SELFCHECK.resolve_options({"samples": "100000", **given})
    with LocalPool(workers) as pool:
        return run_experiment(SELFCHECK, pool, out, options=options, seeds=SEEDS,
                              experiment_seed=seed, progress=None)


def inodes(out):
    return {p.name: p.stat().st_ino for p in (out / "jobs").iterdir()}


def test_rerun_recomputes_only_the_deleted_jobs_and_a_complete_rerun_runs_nothing(tmp_path):
    first = run(tmp_path)
    assert (first.total, first.ran, first.skipped, first.failures) == (9, 9, 0, [])
    table = (tmp_path / "table.csv").read_bytes()
    for key in ("d2-s1", "d5-s3"):
        (tmp_path / "jobs" / f"{key}.json").unlink()
    before = inodes(tmp_path)
    again = run(tmp_path)
    assert (again.ran, again.skipped) == (2, 7)
    after = inodes(tmp_path)
    assert {k: v for k, v in after.items() if k in before} == before  # the others untouched
    assert set(after) - set(before) == {"d2-s1.json", "d5-s3.json"}
    assert (tmp_path / "table.csv").read_bytes() == table
    complete = run(tmp_path, workers=1)
    assert (complete.ran, complete.skipped, complete.peak_rss_kib) == (0, 9, {})
    assert inodes(tmp_path) == after
    assert (tmp_path / "table.csv").read_bytes() == table


def test_results_of_another_seed_or_options_are_not_reused(tmp_path):
    run(tmp_path)
    assert run(tmp_path, seed=1).ran == 9
    assert run(tmp_path, seed=1, dims="2,3").ran == 0  # the same jobs, still stored
    assert run(tmp_path, seed=1, samples="100001").ran == 9


def test_a_failing_job_is_reported_with_params_and_traceback_and_the_others_finish(tmp_path):
    report = run(tmp_path, fail="d3-s2")
    assert (report.ran, len(report.failures), report.table_files) == (8, 1, [])
    failure = report.failures[0]
    assert failure["key"] == "d3-s2" and failure["index"] == 4
    assert failure["params"] == {"dim": 3, "seed": 2, "samples": 100000, "sleep": 0.0,
                                 "fail": True}
    assert failure["seed"] == {"entropy": 0, "spawn_key": [4]}
    assert failure["error"].startswith("RuntimeError: selfcheck job d3-s2 fails on purpose")
    assert "Traceback (most recent call last)" in failure["traceback"]
    assert "in run_job" in failure["traceback"]
    assert json.loads((tmp_path / "failures.json").read_text()) == [failure]
    assert len(list((tmp_path / "jobs").iterdir())) == 8
    assert not (tmp_path / "table.md").exists()
    fixed = run(tmp_path)  # without the failing option: only that job runs, then the table
    assert (fixed.ran, fixed.skipped, fixed.failures) == (1, 8, [])
    assert not (tmp_path / "failures.json").exists()
    assert (tmp_path / "table.md").exists() and (tmp_path / "figure.png").stat().st_size > 1000


def returns_a_list(params, rng_seed):
    return [1]


def returns_no_json(params, rng_seed):
    return {"x": {1, 2}}


@pytest.mark.parametrize("fn, message", [(returns_a_list, "returned a list, not a dict"),
                                         (returns_no_json, "not JSON serializable")])
def test_a_job_whose_result_is_not_a_json_dict_fails(fn, message):
    outcome = execute(fn, "k", {}, job_seed(0, 0))
    assert not outcome.ok and message in outcome.error and "Traceback" in outcome.payload


def test_an_interrupted_write_leaves_the_previous_file_and_no_partial_one(tmp_path, monkeypatch):
    store = ResultStore(tmp_path, "selfcheck")
    job = SELFCHECK.jobs(SELFCHECK.resolve_options({}), [1])[0]
    seed = job_seed(0, job.index)
    store.save(job, seed, json.dumps({"value": 1}), 0.1, "here:1")
    before = store.job_file(job).read_bytes()

    def crash(fd):
        raise OSError("disk gone")
    monkeypatch.setattr(os, "fsync", crash)
    with pytest.raises(OSError, match="disk gone"):
        store.save(job, seed, json.dumps({"value": 2, "pad": "x" * 100_000}), 0.1, "here:1")
    monkeypatch.undo()
    assert store.job_file(job).read_bytes() == before
    assert sorted(p.name for p in (tmp_path / "jobs").iterdir()) == [f"{job.key}.json"]
    assert store.load(job, seed) == {"value": 1}


def test_a_reader_never_sees_a_partial_result_file(tmp_path):
    store = ResultStore(tmp_path, "selfcheck")
    job = SELFCHECK.jobs(SELFCHECK.resolve_options({}), [1])[0]
    seed = job_seed(0, job.index)
    store.save(job, seed, json.dumps({"n": -1}), 0.0, "w:1")
    done = threading.Event()
    seen: list[int] = []

    def read():
        while not done.is_set():
            seen.append(json.loads(store.job_file(job).read_text())["result"]["n"])
    reader = threading.Thread(target=read)
    reader.start()
    try:
        for n in range(300):
            store.save(job, seed, json.dumps({"n": n, "pad": "y" * 20_000}), 0.0, "w:1")
    finally:
        done.set()
        reader.join()
    assert seen and seen == sorted(seen)  # every read parsed: whole files only, in order


def test_ctrl_c_right_after_a_result_is_stored_counts_that_result(tmp_path, monkeypatch):
    # The race of a real Ctrl-C: the result file is in place, the count not yet updated.
    save = ResultStore.save

    def save_then_ctrl_c(self, *args, **kwargs):
        save(self, *args, **kwargs)
        raise KeyboardInterrupt
    monkeypatch.setattr(ResultStore, "save", save_then_ctrl_c)
    report = run(tmp_path, workers=1)
    stored = len(list((tmp_path / "jobs").glob("*.json")))
    assert report.interrupted and stored >= 1
    assert report.finished == stored
