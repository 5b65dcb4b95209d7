"""Declared parameters: one table per node, turned into a frozen, validated config. ROS-free.

Every node of the project describes what it can be told as a :class:`ParameterTable` of
:class:`Param` entries (name, type, default, unit, description, check). The table

- gives the defaults (``defaults()``) and the text of the node's YAML file (``yaml_text()``),
  which each package ships in ``config/<node>.yaml`` and a test keeps equal to the table;
- turns the values a node received (``-p``, ``--params-file`` or none) into a frozen config
  object (``config(values)``), checking each value and the table's cross-field rules, with
  errors that name the parameter and the expected value.

:func:`lff_common.ros.parameters.declare_parameters` declares a table on an rclpy node. The
in-process experiments build the same configs from the same tables, so a session in process
and one over DDS run with the same values.

Values arrive as rcl gives them: an integer where a double is meant (``-p rate:=500``), ``None``
for an empty list given as "not set". Both are normalised here.
"""
from __future__ import annotations

import dataclasses
import math
import textwrap
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Mapping, Sequence

from lff_common import validation

#: Parameter kinds and the Python type of their values in a config.
KINDS = ("string", "bool", "integer", "double", "string_array", "double_array")


@dataclass(frozen=True)
class Param:
    """One declared parameter.

    Attributes
    ----------
    name : the parameter's name
    kind : one of :data:`KINDS`
    default : its value when none is given (tuples for the array kinds)
    description : what it means; ``unit`` is appended where given
    unit : physical unit, e.g. "rad/s" ("" for none)
    choices : the allowed values of a string (empty: any string)
    minimum, maximum : bounds of a number, inclusive (None: unbounded)
    above : an exclusive lower bound of a double (e.g. 0 for "> 0")
    allow_empty : a string may be empty
    check : a further check of the converted value, raising ValueError with what is expected
    """

    name: str
    kind: str
    default: Any
    description: str
    unit: str = ""
    choices: tuple[str, ...] = ()
    minimum: float | None = None
    maximum: float | None = None
    above: float | None = None
    allow_empty: bool = True
    check: Callable[[Any], Any] | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        validation.choice(self.kind, f"{self.name} kind", KINDS)
        # The default must pass its own checks: a table cannot ship a value it refuses.
        object.__setattr__(self, "default", self.convert(self.default))

    @property
    def text(self) -> str:
        """The description with its unit and choices, as ``ros2 param describe`` shows it."""
        text = f"{self.description} [{self.unit}]" if self.unit else self.description
        return f"{text} (one of: {', '.join(self.choices)})" if self.choices else text

    def convert(self, value: Any, prefix: str = "parameter ") -> Any:
        """``value`` checked and in its config form; ValueError naming the parameter (after
        ``prefix``: "" where the value came as a request's field of the same name)."""
        name = f"{prefix}{self.name}"
        if self.kind == "string":
            value = validation.text(value, name, allow_empty=self.allow_empty)
            if self.choices:
                validation.choice(value, name, self.choices)
        elif self.kind == "bool":
            value = validation.flag(value, name)
        elif self.kind == "integer":
            value = validation.count(value, name, minimum=int(self.minimum)
                                     if self.minimum is not None else -2 ** 63,
                                     maximum=None if self.maximum is None else int(self.maximum))
        elif self.kind == "double":
            value = self._bounded(validation.real(value, name), name)
        elif self.kind == "string_array":
            value = validation.names(_sequence(value, name), name, allow_empty=True)
        else:
            value = tuple(self._bounded(validation.real(v, f"each entry of {name}"), name)
                          for v in _sequence(value, name))
        if self.check is not None:
            try:
                self.check(value)
            except ValueError as exc:
                raise ValueError(f"{name}: {exc}") from None
        return value

    def _bounded(self, number: float, name: str) -> float:
        if self.above is not None and not number > self.above:
            raise ValueError(f"{name} must be > {self.above:g}{_unit(self.unit)}, got "
                             f"{number:g}")
        if self.minimum is not None and number < self.minimum:
            raise ValueError(f"{name} must be >= {self.minimum:g}{_unit(self.unit)}, got "
                             f"{number:g}")
        if self.maximum is not None and number > self.maximum:
            raise ValueError(f"{name} must be <= {self.maximum:g}{_unit(self.unit)}, got "
                             f"{number:g}")
        return number


def string(name: str, default: str, description: str, *, choices: Sequence[str] = (),
           allow_empty: bool = True, check: Callable[[Any], Any] | None = None) -> Param:
    """A string parameter (``choices``: the allowed values)."""
    return Param(name, "string", default, description, choices=tuple(choices),
                 allow_empty=allow_empty, check=check)


def flag(name: str, default: bool, description: str) -> Param:
    """A bool parameter."""
    return Param(name, "bool", default, description)


def integer(name: str, default: int, description: str, *, unit: str = "",
            minimum: int | None = None, maximum: int | None = None) -> Param:
    """An integer parameter with inclusive bounds."""
    return Param(name, "integer", default, description, unit=unit, minimum=minimum,
                 maximum=maximum)


def double(name: str, default: float, description: str, *, unit: str = "",
           minimum: float | None = None, maximum: float | None = None,
           above: float | None = None, check: Callable[[Any], Any] | None = None) -> Param:
    """A real-valued parameter (an integer value is accepted and made a float); ``above``: an
    exclusive lower bound."""
    return Param(name, "double", float(default), description, unit=unit, minimum=minimum,
                 maximum=maximum, above=above, check=check)


def strings(name: str, description: str, default: Sequence[str] = ()) -> Param:
    """A list of distinct non-empty strings (e.g. joint names); empty by default."""
    return Param(name, "string_array", tuple(default), description)


def doubles(name: str, description: str, default: Sequence[float] = (), *,
            unit: str = "") -> Param:
    """A list of real numbers; empty by default."""
    return Param(name, "double_array", tuple(default), description, unit=unit)


class ParameterTable:
    """The declared parameters of one node and the frozen config they make.

    Parameters
    ----------
    node : the node's default name (the YAML file's key)
    params : its parameters, in the order they are documented
    rules : cross-field checks, each ``rule(config)`` raising ValueError naming the parameters
    config_name : the class name of the configs (default: ``<Node>Config``)
    """

    def __init__(self, node: str, params: Iterable[Param],
                 rules: Iterable[Callable[[Any], None]] = (), config_name: str = "") -> None:
        self.node = node
        self.params = {p.name: p for p in params}
        self.rules = tuple(rules)
        name = config_name or "".join(w.capitalize() for w in node.split("_")) + "Config"
        self.config_type = dataclasses.make_dataclass(
            name, [(p.name, Any) for p in self.params.values()], frozen=True)
        self.config_type.__doc__ = (f"The validated parameters of the {node} node (see "
                                    f"{__name__}.ParameterTable).")

    def __iter__(self):
        return iter(self.params.values())

    def __contains__(self, name: str) -> bool:
        return name in self.params

    def defaults(self) -> dict[str, Any]:
        """Every parameter's default, by name."""
        return {p.name: p.default for p in self.params.values()}

    def config(self, values: Mapping[str, Any] | None = None, *, prefix: str = "parameter ",
               **overrides: Any) -> Any:
        """A frozen config from ``values`` (and keyword overrides); missing ones default.

        ``prefix`` starts the name in error messages ("" for the fields of a request).

        Raises
        ------
        ValueError
            an unknown name, a value its parameter refuses, or a broken cross-field rule (the
            message names the parameter and what it expects)
        """
        given = {**(values or {}), **overrides}
        unknown = sorted(set(given) - set(self.params))
        if unknown:
            raise ValueError(f"{', '.join(unknown)}: not a parameter of {self.node}; its "
                             f"parameters are {', '.join(self.params)}")
        converted = {name: p.convert(given[name], prefix) if name in given else p.default
                     for name, p in self.params.items()}
        config = self.config_type(**converted)
        for rule in self.rules:
            rule(config)
        return config

    def replace(self, config: Any, *, prefix: str = "parameter ", **changes: Any) -> Any:
        """A copy of ``config`` with ``changes``, checked like :meth:`config`."""
        return self.config({**dataclasses.asdict(config), **changes}, prefix=prefix)

    def yaml_text(self, header: str = "") -> str:
        """The node's YAML parameter file with every default and its description."""
        lines = [f"# {line}" if line else "#" for line in header.splitlines()]
        lines += ["/**:", "  ros__parameters:"]
        for p in self.params.values():
            lines += [f"    # {line}" for line in textwrap.wrap(p.text, 94)]
            lines.append(f"    {p.name}: {_yaml_value(p.default)}")
        return "\n".join(lines) + "\n"


def _sequence(value: Any, name: str) -> tuple:
    # rcl hands an empty list over as None (command line, YAML: "not set") or as [].
    if value is None:
        return ()
    if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
        raise ValueError(f"{name} must be a list, got {value!r}")
    return tuple(value)


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""


def _yaml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, tuple):
        return "[" + ", ".join(_yaml_value(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ".nan"
    if isinstance(value, str):
        plain = value and not any(c in value for c in ":#{}[],&*!|>'\"%@`") and \
            value.strip() == value and value.lower() not in ("true", "false", "null", "yes",
                                                               "no", "on", "off", "~")
        try:
            float(value)
            plain = False
        except ValueError:
            pass
        return value if plain else '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return str(value)
