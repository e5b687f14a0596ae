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
Every ROS 2 and DDS process the tests start stays on loopback, each test in its own domain.

``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` is set for the whole session (child processes
inherit it), and each test gets a ``ROS_DOMAIN_ID`` of its own, so that no test hears
another's nodes. Cyclone DDS processes are started with ``--loopback`` by the tests.

Test modules are collected by pytest itself, unless they hold a launch test that can run
(:func:`pytest_pycollect_makemodule`): launch_testing's plugin imports every module to look for a
launch test, and a module that skips at import inside that plugin (no rclpy, no launch_testing)
skips the whole session.

Domains come from ``WPFCBF_TEST_DOMAINS`` (``FIRST-LAST``, default ``1-100``), shared out
between the workers of ``pytest -n``: give two test runs on one machine ranges that do not
overlap, and neither hears the other.
"""

import importlib
import os
from pathlib import Path
from typing import Optional

import pytest

from ros_support import next_domain

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.pop('ROS_STATIC_PEERS', None)


@pytest.fixture(autouse=True)
def ros_domain(monkeypatch) -> int:
    """Give the test a ROS domain of its own (also the Cyclone DDS domain)."""
    domain = next_domain()
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
    return domain


@pytest.fixture
def executor():
    """Return an rclpy executor in the test's domain; its nodes are destroyed afterwards."""
    import rclpy  # noqa: PLC0415 (only the rclpy tests, which need it, use this fixture)
    from rclpy.executors import SingleThreadedExecutor  # noqa: PLC0415

    rclpy.init()
    ex = SingleThreadedExecutor()
    yield ex
    for node in list(ex.get_nodes()):
        ex.remove_node(node)
        node.destroy_node()
    ex.shutdown()
    rclpy.try_shutdown()


@pytest.hookimpl(tryfirst=True)
def pytest_pycollect_makemodule(module_path: Path, parent) -> Optional[pytest.Module]:
    """
    Collect a test module as pytest does, unless it holds a launch test that can run.

    A launch test module is imported here first: one that skips (or fails) at import is
    collected as a plain module too, whose import then skips (or fails) it alone.
    """
    if module_path.name == '__init__.py':
        return None
    if 'generate_test_description' in module_path.read_text(errors='replace'):
        try:
            importlib.import_module(module_path.stem)
        except (pytest.skip.Exception, pytest.fail.Exception):
            pass
        else:
            return None         # launch_testing's plugin collects it
    return pytest.Module.from_parent(parent, path=module_path)
