"""Every node's parameters: the shipped YAML files hold the declared defaults, every node takes
its file with ``--ros-args --params-file``, and a bad value in a file stops the node with the
parameter's name."""
import os
import subprocess
import sys
from itertools import count
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "ros2_ws" / "src"
_names = count()


def unique(prefix):
    return f"{prefix}_{os.getpid()}_{next(_names)}"


def config_file(package, executable):
    return SRC / package / "config" / f"{executable}.yaml"


def test_every_parameter_file_holds_its_nodes_declared_defaults():
    check = subprocess.run([sys.executable, str(ROOT / "tools" / "param_files.py"), "--check"],
                           capture_output=True, text=True)
    assert check.returncode == 0, check.stdout + check.stderr
    sys.path.insert(0, str(ROOT / "tools"))
    try:
        from param_files import tables
    finally:
        sys.path.pop(0)
    for path, table in tables().items():
        values = yaml.safe_load(path.read_text())["/**"]["ros__parameters"]
        assert {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()} == \
            table.defaults(), path


@pytest.mark.parametrize("package, executable, node", [
    ("lff_sim_bridge", "sim", "sim_bridge"),
    ("lff_learner", "learner", "learner"),
    ("lff_learner", "trial_manager", "trial_manager"),
    ("lff_teach", "teach", "teach"),
])
def test_long_running_nodes_start_from_their_parameter_files(launch, tmp_path, package,
                                                              executable, node):
    overrides = {"model_dir": str(tmp_path / "models")} if executable == "learner" else \
        {"output_dir": str(tmp_path / "demos")} if executable == "teach" else {}
    name = unique(node)
    proc = launch.run(package, executable, name=name, wait_node=name,
                      params_file=config_file(package, executable), params=overrides,
                      extra=(), remaps={"__node": name})
    assert proc.running(), proc.log_text()
    assert "cannot start" not in proc.log_text()


def test_one_shot_nodes_take_their_parameter_files(ros, launch, tmp_path, flipup_demo_bags):
    # The player plays a shipped bag; the demonstrators find no peer within 1 s: what they say
    # shows that they read their files and got as far as their job.
    player = launch.run("lff_teach", "bag_player", name=unique("player"),
                        params_file=config_file("lff_teach", "bag_player"),
                        params={"bag": flipup_demo_bags[0], "rate": 0.0,
                                "wait_for_subscribers": 0.0, "start_delay": 0.0})
    demonstrators = [launch.run("lff_teach", executable, name=unique(executable),
                                params_file=config_file("lff_teach", executable),
                                params={"timeout": 1.0, "sim_node": unique("nobody"),
                                        "teach_node": unique("nobody")}
                                if executable == "demonstrator" else
                                {"timeout": 1.0, "teach_node": unique("nobody"),
                                 "topic": f"/{unique('nobody')}"})
                     for executable in ("demonstrator", "skeleton_demonstrator")]
    ros.wait_until(lambda: not player.running(), 60.0, "the player to finish")
    assert player.poll() == 0, player.log_text()
    for proc in demonstrators:
        ros.wait_until(lambda: not proc.running(), 60.0, f"{proc.name} to exit")
        assert proc.poll() == 2 and "cannot start" not in proc.log_text(), proc.log_text()
        assert "after 1 s" in proc.log_text(), proc.log_text()


def test_a_bad_value_in_a_parameter_file_stops_the_node_naming_it(ros, launch, tmp_path):
    values = yaml.safe_load(config_file("lff_learner", "learner").read_text())
    values["/**"]["ros__parameters"]["k_max"] = 400
    bad = tmp_path / "learner.yaml"
    bad.write_text(yaml.safe_dump(values))
    proc = launch.run("lff_learner", "learner", name=unique("learner"), params_file=bad)
    ros.wait_until(lambda: not proc.running(), 30.0, "the learner to exit")
    assert proc.poll() == 2
    assert "cannot start: parameter k_max must be <= 20, got 400" in proc.log_text()
