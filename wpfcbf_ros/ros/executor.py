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

"""
The executor a node spins in, as its ``executor`` parameter asks.

``events`` is rclpy's EventsExecutor (``rclpy.experimental``): callbacks are dispatched from C++
as the middleware reports them, instead of a wait set that rclpy's
``SingleThreadedExecutor`` rebuilds in Python on every wake-up: with twenty subscriptions a
message costs about a third of the CPU. Jazzy has it since rclpy 7.1.4
(the backport of ros2/rclpy#1391); with an older rclpy, ``events`` falls back to
``single_threaded`` and says so once. The nodes call its ``spin_once`` only: with the Jazzy
wheels, its ``spin()`` and ``spin_until_future_complete`` did not return when a callback
completed the future or shut the context down, and kept a core busy.
"""

import importlib
from typing import Any

from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.node import Node

__all__ = ['make_executor']


def _events_executor() -> Any:
    """Return rclpy's EventsExecutor class, or None where this rclpy has none."""
    # Imported by name: rclpy.experimental came to Jazzy with 7.1.4, after the API index
    # that check_ros_api reads, and an older Jazzy rclpy has no such module.
    try:
        return importlib.import_module('rclpy.experimental').EventsExecutor
    except (ImportError, AttributeError):
        return None


def make_executor(node: Node) -> Executor:
    """Return a new executor of the kind ``node``'s ``executor`` parameter names."""
    kind = node.get_parameter('executor').value
    if kind == 'events':
        events = _events_executor()
        if events is not None:
            return events()
        node.get_logger().warning(
            'executor: events needs rclpy.experimental.EventsExecutor (rclpy 7.1.4 or '
            'later); running on single_threaded')
    return SingleThreadedExecutor()
