"""Declaring node parameters with descriptions, for every node of the project.

rclpy types a parameter by its default, which leaves two gaps these helpers close: a number
given as ``2`` on the command line is an INTEGER and a DOUBLE parameter refuses it, and an empty
list cannot be typed at all (rcl reads ``[]`` as "not set"), so a STRING_ARRAY defaulting to
empty has to be declared by type alone.
"""
from __future__ import annotations

from typing import Any, Mapping

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.exceptions import ParameterUninitializedException
from rclpy.parameter import Parameter

from lff_teach import validation


def declare(node: Node, name: str, default: Any, description: str) -> Any:
    """Declare ``name`` typed by ``default`` (str, bool, int or float) and return its value.

    Raises
    ------
    rclpy.exceptions.InvalidParameterTypeException
        an override of another type (the message names the parameter and both types)
    """
    return node.declare_parameter(name, default,
                                  ParameterDescriptor(description=description)).value


def declare_number(node: Node, name: str, default: float, description: str) -> float:
    """Declare a real-valued parameter that takes ``2`` as well as ``2.0``.

    Returns
    -------
    float
        the value, finite

    Raises
    ------
    ValueError
        the value is not a finite number (the message names the parameter)
    """
    value = node.declare_parameter(
        name, float(default),
        ParameterDescriptor(description=description, dynamic_typing=True)).value
    return validation.real(value, f"parameter {name}")


def declare_string_array(node: Node, name: str, description: str) -> list[str]:
    """Declare a STRING_ARRAY parameter whose default is the empty list.

    Returns
    -------
    list of str
        the override, or [] when none was given (or the YAML file said ``[]``)
    """
    node.declare_parameter(name, Parameter.Type.STRING_ARRAY,
                           ParameterDescriptor(description=description))
    empty = Parameter(name, Parameter.Type.STRING_ARRAY, [])
    return list(node.get_parameter_or(name, empty).value)


def declare_table(node: Node, table: Mapping[str, tuple[Any, str]]) -> None:
    """Declare every ``name: (default, description)`` of ``table``, each the way its default
    needs: a float by :func:`declare_number`, ``Parameter.Type.STRING_ARRAY`` (an empty list) by
    :func:`declare_string_array`, anything else by :func:`declare`; read them back with
    :func:`parameter_value`.

    Raises
    ------
    ValueError, rclpy.exceptions.ParameterException
        an override that does not fit (the message names the parameter)
    """
    for name, (default, description) in table.items():
        if default is Parameter.Type.STRING_ARRAY:
            declare_string_array(node, name, description)
        elif isinstance(default, float):
            declare_number(node, name, default, description)
        else:
            declare(node, name, default, description)


def parameter_value(node: Node, name: str) -> Any:
    """The current value of a declared parameter; [] for a string array never given."""
    try:
        return node.get_parameter(name).value
    except ParameterUninitializedException:
        return []
