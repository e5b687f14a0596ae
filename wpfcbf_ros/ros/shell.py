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

"""What every rclpy shell does the same way: declare and build its logic, tell time, and run."""

from typing import Any, Callable, Mapping, Optional

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.nodes.logic import SetResult
from wpfcbf_ros.params.schema import ParamSpec
from wpfcbf_ros.ros.parameters import declare_from_schema

__all__ = ['build_logic', 'fixed_parameters', 'node_seconds', 'run']


def build_logic(node: Node, schema: Mapping[str, ParamSpec],
                factory: Callable[[dict], Any]) -> Any:
    """
    Declare ``schema`` on ``node`` and build its logic from the values it took.

    The whole set is validated once here (rclpy checks each parameter alone); an invalid file
    stops the node with a fatal log naming the parameter.
    """
    values = declare_from_schema(node, schema)
    try:
        return factory(values)
    except ParameterError as exc:
        node.get_logger().fatal(f'invalid parameters: {exc}')
        raise


def fixed_parameters(what: str) -> Callable[[Any], SetResult]:
    """Return a logic-style setter that rejects every change of a node's fixed parameters."""
    def reject(values: Any) -> SetResult:
        return SetResult(False, f'{what} parameters are fixed at start; restart the node')
    return reject


def node_seconds(node: Node) -> float:
    """Return the node's clock in seconds."""
    return node.get_clock().now().nanoseconds * 1e-9


def run(make_node: Callable[[], Node], args=None,
        finished: Optional[Callable[[Any], bool]] = None) -> None:
    """
    Run a node the Jazzy way: init, spin, clean exit (code 0) on SIGINT or shutdown.

    With ``finished`` the node is spun until ``finished(node)`` is true. Invalid parameters
    (already logged as fatal by :func:`build_logic`) exit with code 1, without a traceback.
    """
    rclpy.init(args=args)
    node = None
    failed = False
    try:
        node = make_node()
        if finished is None:
            rclpy.spin(node)
        else:
            while rclpy.ok() and not finished(node):
                rclpy.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ParameterError:
        failed = True
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    if failed:
        raise SystemExit(1)
