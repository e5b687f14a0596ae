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

"""The ``executor`` parameter under real rclpy: which executor a node gets, and the fallback."""

import importlib

import pytest

from ros_support import require_rclpy

rclpy = require_rclpy()
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from wpfcbf_ros.ros import executor as executor_module  # noqa: E402
from wpfcbf_ros.ros.executor import make_executor  # noqa: E402


@pytest.fixture
def node():
    rclpy.init()
    made = []

    def make(kind):
        made.append(rclpy.create_node(
            'executor_test', parameter_overrides=[Parameter('executor', value=kind)],
            automatically_declare_parameters_from_overrides=True))
        return made[-1]
    yield make
    for n in made:
        n.destroy_node()
    rclpy.try_shutdown()


def _spins(ex, n) -> bool:
    """Run a timer of ``n`` on ``ex`` and say whether it fired."""
    fired = []
    timer = n.create_timer(0.01, lambda: fired.append(True))
    ex.add_node(n)
    for _ in range(100):
        if fired:
            break
        ex.spin_once(timeout_sec=0.05)
    n.destroy_timer(timer)
    ex.shutdown()
    return bool(fired)


def test_events_gives_the_events_executor(node):
    n = node('events')
    ex = make_executor(n)
    assert type(ex).__name__ == 'EventsExecutor'
    assert _spins(ex, n)


def test_single_threaded_gives_the_single_threaded_executor(node):
    n = node('single_threaded')
    ex = make_executor(n)
    assert isinstance(ex, SingleThreadedExecutor)
    assert _spins(ex, n)


def test_events_falls_back_with_a_warning_where_rclpy_has_no_events_executor(node, monkeypatch,
                                                                             capfd):
    real = importlib.import_module

    def older_rclpy(name, *args):
        if name == 'rclpy.experimental':
            raise ModuleNotFoundError(f"No module named '{name}'")
        return real(name, *args)
    monkeypatch.setattr(executor_module.importlib, 'import_module', older_rclpy)
    n = node('events')
    ex = make_executor(n)
    assert isinstance(ex, SingleThreadedExecutor)
    log = capfd.readouterr().err
    assert 'WARN' in log and 'rclpy 7.1.4 or later' in log, log
    assert _spins(ex, n)
