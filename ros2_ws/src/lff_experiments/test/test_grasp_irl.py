"""The grasp IRL experiment ([XLZ19] Table I): the reference rows of the demonstrations
themselves, and the table's grasp counts for policies and demonstrations."""
import shutil
from pathlib import Path

import numpy as np

from lff_common.bags import read_bag
from lff_experiments import registry
from lff_experiments.experiment import Job, JobResult
from lff_experiments.seeding import job_seed

EXPERIMENT = registry.get("grasp_irl")
SHIPPED = Path(__file__).resolve().parents[4] / "bags" / "grasp" / "cuboid"


def test_the_demonstration_rows_score_the_training_sets_own_demonstrations(tmp_path):
    kept = {True: [], False: []}
    for bag in sorted(p.parent for p in SHIPPED.glob("*/metadata.yaml")):
        info = read_bag(bag, topics=["/lff/demo_info"]).messages["/lff/demo_info"][-1][1]
        success = info.success
        if len(kept[success]) < (8 if success else 4):
            kept[success].append(bag)
            shutil.copytree(bag, tmp_path / "cuboid" / bag.name)
        if len(kept[True]) + len(kept[False]) == 12:
            break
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
