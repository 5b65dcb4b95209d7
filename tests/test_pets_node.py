"""The pets node over DDS ([HDM20] PETS on the UR5 peg-in-hole): a short session against the sim
bridge in lockstep (one random and one planned episode of a few plans, a small planner), each
episode's labelled outcome on ~/episode_outcome, the exit status; bad demonstrations refused
with exit status 2 and the bag named."""
import re
from pathlib import Path

from lff_common.outcome import ExitCode

SHORT = {"condition": "no_demo", "episodes": 1, "random_episodes": 1, "steps": 4,
         "candidates": 20, "elites": 5, "iterations": 2, "epochs": 2}


def test_a_short_pets_session_runs_over_dds(ros, launch):
    launch.run("lff_sim_bridge", "sim", params={"robot": "ur5", "task": "peg_in_hole",
                                                 "rate": 100.0, "lockstep_timeout": 60.0},
               wait_node="sim_bridge")
    proc = launch.run("lff_learner", "pets", params=SHORT)
    status = proc.popen.wait(240)
    log = proc.log_text()
    assert status in (ExitCode.DONE, ExitCode.NOT_AS_INTENDED), log
    episodes = re.findall(r"episode +(\d+)(?: \(random\))? +(INSERTED|not inserted) +x-y-z error "
                          r"\(([-+\d., ]+)\) mm, (\d+) plans", log)
    assert [e[0] for e in episodes] == ["1", "2"], log
    assert all(e[3] == "4" for e in episodes), log   # every plan answered, in lockstep


def test_demonstrations_that_are_no_device_bags_are_refused_by_name(ros, launch):
    wam_bag = Path(__file__).resolve().parents[1] / "bags" / "flipup" / "too_little"
    proc = launch.run("lff_learner", "pets", params={
        **SHORT, "condition": "success_failure", "demo_bags": [str(wam_bag)]})
    assert proc.popen.wait(60) == ExitCode.NOT_DONE
    assert "too_little" in proc.log_text() and "cannot build the reference" in proc.log_text()
