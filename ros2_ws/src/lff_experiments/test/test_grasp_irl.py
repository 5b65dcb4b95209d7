"""The grasp IRL experiment ([XLZ19] Table I): the reference rows of the demonstrations
themselves, and the table's grasp counts for policies and demonstrations."""
import shutil
from pathlib import Path

import numpy as np
import pytest

from lff_common.bags import read_bag
from lff_experiments import registry
from lff_experiments.experiment import ExperimentError, Job, JobResult
from lff_experiments.seeding import job_seed

EXPERIMENT = registry.get("grasp_irl")
SHIPPED = Path(__file__).resolve().parents[4] / "bags" / "grasp" / "cuboid"


def _copy_shipped(tmp_path):
    """8 successful and 4 failed cuboid bags in ``tmp_path/cuboid``."""
    kept = {True: [], False: []}
    for bag in sorted(p.parent for p in SHIPPED.glob("*/metadata.yaml")):
        info = read_bag(bag, topics=["/lff/demo_info"]).messages["/lff/demo_info"][-1][1]
        success = info.success
        if len(kept[success]) < (8 if success else 4):
            kept[success].append(bag)
            shutil.copytree(bag, tmp_path / "cuboid" / bag.name)
        if len(kept[True]) + len(kept[False]) == 12:
            break


def test_the_demonstration_rows_score_the_training_sets_own_demonstrations(tmp_path):
    _copy_shipped(tmp_path)
    options = EXPERIMENT.resolve_options({"methods": "demos_d,demos_f", "objects": "cuboid",
                                          "ratios": "2:1", "total": "6", "bags": str(tmp_path)})
    jobs = EXPERIMENT.jobs(options, [1])
    assert [j.key for j in jobs] == ["demos_d-cuboid-2to1-s1", "demos_f-cuboid-2to1-s1"]
    d, f = (EXPERIMENT.job_function(j.params, job_seed(0, j.index)) for j in jobs)
    assert (d["final"]["grasped"], d["final"]["trials"]) == (4, 4)
    assert (f["final"]["grasped"], f["final"]["trials"]) == (0, 2)
    assert d["train_sizes"] == f["train_sizes"] == [4, 2]
    # a person's successful grasp scores like the other successes; a failed one does not
    assert d["final"]["mse"] < 5.0 < 15.0 < f["final"]["mse"]  # measured: 2.9 and 27.2


def test_every_method_of_a_cell_trains_on_one_training_set_whatever_runs_beside_it(tmp_path):
    _copy_shipped(tmp_path)
    given = {"objects": "cuboid", "ratios": "2:1", "total": "6", "episodes": "1",
             "eval_every": "1", "clone_steps": "5", "bags": str(tmp_path)}

    def results(methods, seeds=(1,), experiment_seed=0):
        jobs = EXPERIMENT.jobs(EXPERIMENT.resolve_options({**given, "methods": methods}), seeds)
        return {j.key: EXPERIMENT.job_function(j.params, job_seed(experiment_seed, j.index))
                for j in jobs}

    full = results("demos_d,demos_f,bc,maxent")
    sets = {key: result["train_set"] for key, result in full.items()}
    assert len({str(s) for s in sets.values()}) == 1
    assert [len(s) for s in sets["bc-cuboid-2to1-s1"].values()] == [4, 2]
    # a run of one method, at another index, reproduces that method's row of the full run
    alone = results("maxent")["maxent-cuboid-2to1-s1"]
    measured = {"seconds", "peak_rss_mib"}  # the machine's, not the method's
    assert {k: v for k, v in alone.items() if k not in measured} == \
        {k: v for k, v in full["maxent-cuboid-2to1-s1"].items() if k not in measured}
    # other replication seeds and another experiment seed draw other sets
    others = results("demos_d", seeds=(1, 2, 3, 4))
    assert len({str(r["train_set"]) for r in others.values()}) > 1
    assert any(results("demos_d", seeds=(s,), experiment_seed=5)[f"demos_d-cuboid-2to1-s{s}"]
               ["train_set"] != others[f"demos_d-cuboid-2to1-s{s}"]["train_set"]
               for s in (1, 2, 3, 4))


def test_the_policy_walk_coefficients_reach_its_rows_likelihood_and_no_other_row(tmp_path):
    _copy_shipped(tmp_path)
    given = {"methods": "birlf,birlf_a,birl,maxent", "objects": "cuboid", "ratios": "2:1",
             "total": "6", "episodes": "2", "eval_every": "2", "clone_steps": "50",
             "bags": str(tmp_path)}
    walks = {}
    for beta in ("0", "1e9"):
        jobs = EXPERIMENT.jobs(EXPERIMENT.resolve_options({**given, "beta": beta}), [1])
        birlf, birlf_a, birl, maxent = jobs
        assert (birlf.params["alpha"], birlf.params["beta"]) == (1.0, float(beta))
        assert (birlf_a.params["beta1"], birlf_a.params["beta2"]) == (1e2, 1e3)
        assert birl.params["alpha"] == 1.0
        coefficients = {"alpha", "beta", "beta1", "beta2"}
        assert set(birlf_a.params) & coefficients == {"beta1", "beta2"}
        assert set(birl.params) & coefficients == {"alpha"}
        assert not set(maxent.params) & coefficients
        walks[beta] = EXPERIMENT.job_function(birlf.params, job_seed(0, birlf.index))["walk"]
    assert walks["0"]["potential_change"] == 0.0 and walks["0"]["potential_outweighs"] == 0.0
    assert walks["1e9"]["potential_outweighs"] == 1.0
    for name, value, expected in (("beta", "-1", ">= 0, got -1.0"), ("alpha", "0", "> 0, got 0.0"),
                                  ("beta2", "nan", "finite, got 'nan'")):
        with pytest.raises(ExperimentError, match=f"option '{name}' must be {expected}"):
            EXPERIMENT.jobs(EXPERIMENT.resolve_options({**given, name: value}), [1])


def test_the_table_counts_grasps_of_final_policies_and_of_demonstrations():
    def result(method, **final):
        params = {"method": method, "object": "cuboid", "ratio": "2:1"}
        curve = [] if method.startswith("demos") else [{"episode": 1, "avd": 0.1, "mse": 9.0}]
        return JobResult(Job(f"{method}-{len(final)}", params, 0),
                         {"curve": curve, "final": {"mse": 9.0, "avd": 0.1, **final}})
    results = [result("birlf", success=True), result("birlf", success=False),
               result("demos_d", grasped=40, trials=40), result("demos_f", grasped=0, trials=20)]
    reduction = EXPERIMENT.reduce(results, {})
    table = {row[0]: row for row in reduction.table.rows}
    grasps = reduction.table.columns.index("2:1 cuboid grasps")
    assert table["BIRLF"][grasps] == "1/2"
    assert table["D itself (ours)"][grasps] == "40/40"
    assert table["F itself (ours)"][grasps] == "0/20"
    assert table["D itself (ours)"][reduction.table.columns.index("2:1 cuboid paper %")] is None
    lines = reduction.figure.axes[0].get_lines()
    labelled = [line.get_label() for line in lines if not line.get_label().startswith("_")]
    assert labelled == ["BIRLF"]
    assert np.isfinite(lines[0].get_ydata()).all()
