"""The multidonut experiment ([GB12] Table 2) on a small sweep of the abstract platform: jobs,
the table's shape (players with their attempts, one column per model, ranks, censored runs),
the same table from 1 and 2 workers, and its option errors."""
import csv
import io

import pytest

from lff_experiments.executors import LocalPool
from lff_experiments.experiment import ExperimentError
from lff_experiments.multidonut import EXPERIMENT, default_bags
from lff_experiments.registry import get
from lff_experiments.runner import run_experiment

SMALL = {"platforms": "abstract_4d", "players": "S,K", "models": "positive,last,variable",
         "abstract_trials": "60"}


def run(out, workers):
    options = EXPERIMENT.resolve_options(SMALL)
    with LocalPool(workers) as pool:
        return run_experiment(EXPERIMENT, pool, out, options=options, seeds=[1, 2],
                              progress=None)


def test_a_small_table_2(tmp_path):
    assert get("multidonut") is EXPERIMENT
    report = run(tmp_path / "one", 1)
    assert (report.total, report.failures) == (12, [])
    rows = list(csv.reader(io.StringIO((tmp_path / "one" / "table.csv").read_text())))
    assert rows[0] == ["platform", "player (attempts)", "positive", "last", "variable",
                       "censored (model runs)"]
    players = [r[1] for r in rows[1:3]]
    assert [p.split(" ")[0] for p in players] == ["S", "K"]
    assert all(p.endswith(")") and int(p.split("(")[1][:-1]) > 20 for p in players)
    for row in rows[1:3]:   # mean trials over the restarts, within the budget
        assert all(1 <= float(v) <= 60 for v in row[2:5])
        for part in filter(None, row[5].split(", ")):
            model, count = part.split(" ")
            assert model in ("positive", "last", "variable") and 1 <= int(count) <= 2
    assert rows[3][:2] == ["abstract_4d", "mean rank"]
    assert rows[-2][:2] == ["all", "mean rank"]
    assert all(1 <= float(v) <= 3 for v in rows[-2][2:5])   # three models ranked
    assert rows[-1][:2] == ["all", "best at (pairs)"] and sum(map(int, rows[-1][2:5])) >= 2
    assert (tmp_path / "one" / "figure.png").stat().st_size > 10_000
    run(tmp_path / "two", 2)
    assert (tmp_path / "two" / "table.csv").read_bytes() == \
        (tmp_path / "one" / "table.csv").read_bytes()


@pytest.mark.parametrize("given, message", [
    ({"platforms": "golf"}, "option 'platforms': unknown golf"),
    ({"models": "last,best"}, "option 'models': unknown best"),
    ({"players": "S,S"}, "option 'players' must list distinct names"),
    ({"players": "Z"}, "no bag of player Z at golf_wavy"),
    ({"golf_trials": "0"}, "option 'golf_trials' must be >= 1"),
    ({"weights": "uniform"}, "option 'weights' must be linear or exponential"),
])
def test_bad_options_are_named(given, message):
    with pytest.raises(ExperimentError, match=message):
        EXPERIMENT.jobs(EXPERIMENT.resolve_options(given), [1])


def test_the_default_sweep_is_every_platform_player_model_and_restart():
    jobs = EXPERIMENT.jobs(EXPERIMENT.resolve_options({}), [1, 2])
    assert len(jobs) == 5 * 6 * 8 * 2
    assert jobs[0].key == "golf_wavy-S-positive-s1"
    assert jobs[0].params["bag"] == str((default_bags() / "golf_wavy" / "player_S").resolve())
    assert {j.params["max_trials"] for j in jobs if j.params["platform"] == "abstract_4d"} == \
        {EXPERIMENT.options["abstract_trials"].default}
