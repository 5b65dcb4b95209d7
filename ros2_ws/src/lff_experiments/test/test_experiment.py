"""The experiment model, the registry and the table: errors name the bad field."""
import math

import numpy as np
import pytest

from lff_experiments import registry
from lff_experiments.experiment import Experiment, ExperimentError, Option, plain_json_params
from lff_experiments.selfcheck import EXPERIMENT as SELFCHECK
from lff_experiments.selfcheck import ball_volume, run_job
from lff_experiments.table import Table


def test_registry_knows_selfcheck_and_names_the_known_ones():
    assert "selfcheck" in registry.names()
    assert registry.get("selfcheck") is SELFCHECK
    with pytest.raises(registry.UnknownExperiment, match="unknown experiment 'nope'; known "
                                                         "experiments: .*selfcheck"):
        registry.get("nope")


def test_registering_another_experiment_under_a_taken_name_fails():
    clone = Experiment("selfcheck", "x", run_job, SELFCHECK.make_jobs, SELFCHECK.reduce)
    with pytest.raises(ValueError, match="already registered"):
        registry.register(clone)


def test_job_function_must_be_module_level():
    with pytest.raises(ExperimentError, match="module-level"):
        Experiment("lam", "x", lambda p, s: {}, SELFCHECK.make_jobs, SELFCHECK.reduce)


def test_options_parse_by_the_defaults_type_and_errors_name_the_option():
    assert SELFCHECK.resolve_options({"samples": "5", "sleep": "0.5"}) == {
        "dims": "2,3,5", "samples": 5, "sleep": 0.5, "fail": ""}
    with pytest.raises(ExperimentError, match="no option 'smaples'; its options: dims, fail"):
        SELFCHECK.resolve_options({"smaples": "5"})
    with pytest.raises(ExperimentError, match="option 'samples' must be an int, got 'x'"):
        SELFCHECK.resolve_options({"samples": "x"})
    with pytest.raises(ExperimentError, match="option 'sleep' must be finite"):
        SELFCHECK.resolve_options({"sleep": "nan"})
    assert Option(False, "").parse("flag", "yes") is True
    with pytest.raises(ExperimentError, match="option 'flag' is a boolean"):
        Option(False, "").parse("flag", "maybe")


def test_job_list_is_checked():
    options = SELFCHECK.resolve_options({})
    jobs = SELFCHECK.jobs(options, [1, 2])
    assert [j.key for j in jobs] == ["d2-s1", "d2-s2", "d3-s1", "d3-s2", "d5-s1", "d5-s2"]
    assert [j.index for j in jobs] == list(range(6))
    for bad, message in [({"dims": "2,x"}, "option 'dims'"), ({"dims": "0"}, "option 'dims'"),
                         ({"samples": "0"}, "option 'samples'"),
                         ({"fail": "d9-s1"}, "option 'fail': no job 'd9-s1'")]:
        with pytest.raises(ExperimentError, match=message):
            SELFCHECK.jobs(SELFCHECK.resolve_options(bad), [1])

    def make(keys_params):
        return Experiment("t", "t", run_job, lambda o, s: keys_params, SELFCHECK.reduce)
    with pytest.raises(ExperimentError, match="key 'a b'"):
        make([("a b", {})]).jobs({}, [1])
    with pytest.raises(ExperimentError, match="key 'a' is repeated"):
        make([("a", {}), ("a", {})]).jobs({}, [1])
    with pytest.raises(ExperimentError, match="made no jobs"):
        make([]).jobs({}, [1])


@pytest.mark.parametrize("params", [{"x": (1, 2)}, {"x": float("nan")}, {1: 2},
                                    {"x": np.int64(3)}, {"x": {"y": object()}}, [1]])
def test_params_must_be_plain_json(params):
    with pytest.raises(ExperimentError, match="experiment 'e', job 'k': params"):
        plain_json_params("e", "k", params)


def test_selfcheck_job_is_a_pure_function_of_params_and_seed():
    params = {"dim": 3, "seed": 1, "samples": 300_001, "sleep": 0.0}
    a = run_job(dict(params), np.random.SeedSequence(0, spawn_key=(4,)))
    b = run_job(dict(params), np.random.SeedSequence(0, spawn_key=(4,)))
    c = run_job(dict(params), np.random.SeedSequence(0, spawn_key=(5,)))
    assert a == b and a != c
    assert a["samples"] == 300_001 and abs(a["estimate"] - ball_volume(3)) < 0.05
    assert ball_volume(2) == pytest.approx(math.pi) and ball_volume(3) == pytest.approx(4 / 3 * math.pi)


def test_table_markdown_and_csv():
    table = Table(["name", "value", "ok"], [["a|b", 1.0 / 3, True], ["c", float("nan"), None]])
    assert table.to_markdown() == ("| name |  value | ok  |\n"
                                   "|------|-------:|-----|\n"
                                   "| a\\|b | 0.3333 | yes |\n"
                                   "| c    |    nan |     |\n")
    assert table.to_csv() == "name,value,ok\na|b,0.3333333333333333,True\nc,nan,\n"
    with pytest.raises(ValueError, match="row 0 has 1 cells for 2 columns"):
        Table(["a", "b"], [[1]])
    with pytest.raises(ValueError, match="row 0, column 'a': list"):
        Table(["a"], [[[1]]])
