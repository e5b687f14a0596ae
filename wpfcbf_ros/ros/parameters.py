# Copyright 2026 The wpfcbf_ros authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Declare a node's parameters from the table, and route changes through the node logic."""

import array
from typing import Any, Callable, Dict, List, Mapping

from rcl_interfaces.msg import (  # type: ignore[import-untyped]
    FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult)
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.params.qos_overrides import is_qos_override
from wpfcbf_ros.params.ros_declarations import ros_declaration
from wpfcbf_ros.params.schema import ParamSpec

__all__ = ['declare_from_schema', 'python_value', 'validation_callback']

_TYPES = {
    'bool': Parameter.Type.BOOL,
    'integer': Parameter.Type.INTEGER,
    'double': Parameter.Type.DOUBLE,
    'string': Parameter.Type.STRING,
    'double_array': Parameter.Type.DOUBLE_ARRAY,
    'string_array': Parameter.Type.STRING_ARRAY,
}


def python_value(value: Any) -> Any:
    """Plain Python value of a parameter (rclpy gives ``array.array`` for number arrays)."""
    if isinstance(value, array.array):
        return list(value)
    return value


def declare_from_schema(node: Node, schema: Mapping[str, ParamSpec]) -> Dict[str, Any]:
    """
    Declare every parameter of ``schema`` on ``node`` and return the values it took.

    ROS checks types and closed ranges here; the caller then validates the whole set with the
    node logic (cross-parameter rules), before it registers :func:`validation_callback`.
    Parameters rclpy declares itself (``use_sim_time``) are read, not declared again.

    Raises
    ------
    ParameterError
        rclpy rejected an override (its type, or a descriptor's range); names the parameter.

    """
    values: Dict[str, Any] = {}
    for spec in schema.values():
        if node.has_parameter(spec.name):      # an empty array, declared by type: still unset
            value = python_value(node.get_parameter_or(spec.name).value)
            values[spec.name] = [] if value is None else value
            continue
        decl = ros_declaration(spec)
        descriptor = ParameterDescriptor(
            description=decl.description, additional_constraints=decl.additional_constraints,
            read_only=decl.read_only)
        if decl.floating_point_range is not None:
            lo, hi = decl.floating_point_range
            descriptor.floating_point_range = [FloatingPointRange(from_value=lo, to_value=hi,
                                                                  step=0.0)]
        if decl.integer_range is not None:
            lo, hi, step = decl.integer_range
            descriptor.integer_range = [IntegerRange(from_value=lo, to_value=hi, step=step)]
        default = decl.default if decl.default is not None else _TYPES[decl.type]
        try:
            parameter = node.declare_parameter(decl.name, default, descriptor)
        except ParameterException as exc:
            raise ParameterError(decl.name, f'rejected by rclpy: {exc.args[0]}') from None
        value = python_value(parameter.value)
        if value is None:      # declared by type and not overridden: an empty array
            value = []
        values[decl.name] = value
    return values


def validation_callback(apply: Callable[[Dict[str, Any]], Any]) -> Callable:
    """
    Return an ``add_on_set_parameters_callback`` callback that hands changes to ``apply``.

    ``apply(values)`` validates and applies atomically and returns an object with
    ``successful`` and ``reason`` (the logic's ``SetResult``); on rejection nothing changes.
    The QoS override parameters (``qos_overrides.``...), which rclpy declares read-only as the
    node creates its publishers and subscriptions, are rclpy's to check, not the logic's:
    ``apply`` is not called for them.
    """
    def callback(parameters: List[Parameter]) -> SetParametersResult:
        values = {p.name: python_value(p.value) for p in parameters
                  if not is_qos_override(p.name)}
        if not values:
            return SetParametersResult(successful=True)
        result = apply(values)
        return SetParametersResult(successful=result.successful, reason=result.reason)
    return callback
