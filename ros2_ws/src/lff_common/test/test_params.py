"""Declared parameter tables (ROS-free): conversion of rcl's values, checks that name the
parameter, cross-field rules, frozen configs and the YAML text."""
import math

import pytest
import yaml

from lff_common import params

TABLE = params.ParameterTable("demo_node", [
    params.string("method", "dmm", "the method", choices=("dmm", "mean")),
    params.double("rate", 500.0, "control rate", unit="Hz", above=0.0),
    params.integer("k_max", 8, "components", minimum=1, maximum=20),
    params.flag("stream", True, "stream commands"),
    params.strings("joints", "joint names"),
    params.doubles("start", "start positions", unit="rad"),
    params.string("topic", "/joint_states", "input", allow_empty=False),
], rules=[lambda c: None if c.k_max != 13 else (_ for _ in ()).throw(
    ValueError("parameter k_max must not be 13"))])


def test_defaults_make_a_frozen_config_of_the_declared_fields():
    config = TABLE.config()
    assert (config.method, config.rate, config.k_max, config.stream, config.joints,
            config.start) == ("dmm", 500.0, 8, True, (), ())
    assert type(config).__name__ == "DemoNodeConfig"
    with pytest.raises(Exception):
        config.rate = 1.0


def test_values_as_rcl_gives_them_are_normalised():
    # an int for a double, None for an empty list (rcl: "not set"), lists for tuples
    config = TABLE.config({"rate": 250, "joints": ["a", "b"], "start": None})
    assert config.rate == 250.0 and isinstance(config.rate, float)
    assert config.joints == ("a", "b") and config.start == ()


@pytest.mark.parametrize("values, message", [
    ({"method": "gmr"}, "parameter method must be one of dmm, mean; got 'gmr'"),
    ({"rate": 0.0}, "parameter rate must be > 0 Hz, got 0"),
    ({"rate": math.nan}, "parameter rate must be finite"),
    ({"k_max": 40}, "parameter k_max must be <= 20, got 40"),
    ({"k_max": 2.0}, "parameter k_max must be an integer"),
    ({"stream": 1}, "parameter stream must be a bool"),
    ({"joints": ["a", "a"]}, "must not repeat names"),
    ({"start": [0.0, "x"]}, "each entry of parameter start must be a real number"),
    ({"topic": ""}, "parameter topic must not be empty"),
    ({"k_max": 13}, "parameter k_max must not be 13"),
    ({"nope": 1}, "nope: not a parameter of demo_node"),
])
def test_bad_values_are_refused_naming_the_parameter(values, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[")):
        TABLE.config(values)


def test_replace_checks_a_request_field_by_its_own_name():
    config = TABLE.config()
    assert TABLE.replace(config, k_max=3).k_max == 3 and config.k_max == 8
    with pytest.raises(ValueError, match=r"^k_max must be <= 20"):
        TABLE.replace(config, prefix="", k_max=21)


def test_the_yaml_text_parses_to_the_defaults_under_every_node_name():
    text = TABLE.yaml_text("a header")
    assert text.startswith("# a header\n")
    values = yaml.safe_load(text)["/**"]["ros__parameters"]
    assert {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()} == \
        TABLE.defaults()
    assert "# control rate [Hz]" in text and "(one of: dmm, mean)" in text


def test_a_table_cannot_ship_a_default_it_refuses():
    with pytest.raises(ValueError, match="parameter rate must be > 0"):
        params.double("rate", 0.0, "control rate", above=0.0)
