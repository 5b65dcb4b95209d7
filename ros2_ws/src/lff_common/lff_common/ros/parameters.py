"""Declaring a node's :class:`~lff_common.params.ParameterTable` on an rclpy node.

Every parameter is declared read-only with dynamic typing: rclpy types a parameter by its
default, so without it ``-p rate:=500`` (an INTEGER) would be refused for a DOUBLE and an empty
list could not be declared at all; the table checks the values itself and names the parameter
in its errors. A node reads its parameters once, into a frozen config, at start-up.
"""
from __future__ import annotations

from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node

from lff_common.params import ParameterTable


def declare_parameters(node: Node, table: ParameterTable) -> Any:
    """Declare every parameter of ``table`` on ``node`` and return the validated config.

    Raises
    ------
    ValueError
        a value the table refuses (the message names the parameter and the expected value)
    """
    values = {}
    for param in table:
        default = list(param.default) if isinstance(param.default, tuple) else param.default
        values[param.name] = node.declare_parameter(param.name, default, ParameterDescriptor(
            description=param.text, dynamic_typing=True, read_only=True)).value
    return table.config(values)
