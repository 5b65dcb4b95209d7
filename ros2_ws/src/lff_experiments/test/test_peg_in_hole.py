"""The peg-in-hole experiment ([HDM20] Table I): its jobs and keys, the options that leave the
default jobs as they were, bad options named."""
import pytest

from lff_experiments import registry
from lff_experiments.experiment import ExperimentError
from lff_experiments.peg_in_hole import FORCE_LIMIT, REFERENCES
from lff_learner.pets_session import PetsSettings
from lff_learner.reference import REFERENCES as LEARNER_REFERENCES

EXPERIMENT = registry.get("peg_in_hole")


def test_paired_jobs_per_condition_and_seed_with_the_options_in_their_keys():
    default = EXPERIMENT.jobs(EXPERIMENT.resolve_options({}), [1, 2])
    assert [j.key for j in default] == [f"{c}-s{s}" for c in
                                        ("success_failure", "success_only", "no_demo")
                                        for s in (1, 2)]
    assert all(set(j.params) == {"condition", "seed", "episodes", "bags"} for j in default)
    pose = EXPERIMENT.jobs(EXPERIMENT.resolve_options(
        {"reference": "pose", "force_limit": "1000", "conditions": "success_only"}), [3])
    assert [j.key for j in pose] == ["success_only-pose-f1000-s3"]
    assert pose[0].params["reference"] == "pose" and pose[0].params["force_limit"] == 1000.0
    assert FORCE_LIMIT == PetsSettings().force_limit and REFERENCES == LEARNER_REFERENCES


@pytest.mark.parametrize("given, message", [
    ({"reference": "orientation"}, "option 'reference'"),
    ({"force_limit": "0"}, "option 'force_limit'"),
    ({"conditions": "demo"}, "option 'conditions'"),
])
def test_bad_options_name_the_option(given, message):
    with pytest.raises(ExperimentError, match=message):
        EXPERIMENT.jobs(EXPERIMENT.resolve_options(given), [1])
