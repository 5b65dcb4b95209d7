"""config/learner.yaml documents the learner node's declared defaults: the two never drift."""
from pathlib import Path

import yaml
from rclpy.parameter import Parameter

from lff_learner.nodes.learner import PARAMETERS

CONFIG = Path(__file__).resolve().parent.parent / "config" / "learner.yaml"


def test_config_file_holds_every_declared_default():
    values = yaml.safe_load(CONFIG.read_text())["learner"]["ros__parameters"]
    defaults = {name: default for name, (default, _) in PARAMETERS.items()
                if not isinstance(default, Parameter.Type)}
    assert values == defaults
