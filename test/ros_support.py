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

"""Real rclpy for a test: skip without it, fail in CI (``WPFCBF_REQUIRE_ROS=1``)."""

import atexit
import contextlib
import itertools
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from typing import Dict, List, Optional, Sequence, Tuple

from ament_support import PACKAGE_ROOT, skip_or_fail

#: The command that starts one of the package's ROS 2 executables, as its console script does.
EXECUTABLE = [sys.executable, '-m', 'wpfcbf_ros.ros']
INSTALL_HINT = ("rclpy (ROS 2 Jazzy) is not installed: pip install '.[ros]' (the PyPI wheels of "
                'Jazzy) or source /opt/ros/jazzy/setup.bash')


def _domain_range() -> Tuple[int, int]:
    """
    Return the first and last ROS domain of this test process.

    ``WPFCBF_TEST_DOMAINS`` (``FIRST-LAST``, default ``1-100``), split in equal shares between
    the workers of ``pytest -n`` (pytest-xdist), so that no two workers share a domain.
    """
    first, last = (int(n) for n in os.environ.get('WPFCBF_TEST_DOMAINS', '1-100').split('-'))
    workers = int(os.environ.get('PYTEST_XDIST_WORKER_COUNT', '1'))
    worker = int(os.environ.get('PYTEST_XDIST_WORKER', 'gw0')[len('gw'):])
    share = (last - first + 1) // workers
    if share < 1:
        raise ValueError(f'WPFCBF_TEST_DOMAINS: {first}-{last} has fewer domains than the '
                         f'{workers} workers')
    return first + worker * share, first + (worker + 1) * share - 1


_FIRST, _LAST = _domain_range()
# One domain per test, in turn through the range, starting from this session's process id.
_DOMAINS = itertools.count(os.getpid() % (_LAST - _FIRST + 1))


def next_domain() -> int:
    """Return the next ROS domain of this test session (``WPFCBF_TEST_DOMAINS``)."""
    return _FIRST + next(_DOMAINS) % (_LAST - _FIRST + 1)


def require_rclpy():
    """Import rclpy, or skip the test module (fail it where WPFCBF_REQUIRE_ROS=1)."""
    try:
        import rclpy  # noqa: PLC0415
    except ImportError as exc:
        skip_or_fail(f'{INSTALL_HINT} ({exc})', 'WPFCBF_REQUIRE_ROS')
    return rclpy


def require_launch():
    """
    Import launch_testing, or skip the test module (fail it where WPFCBF_REQUIRE_LAUNCH=1).

    Jazzy's launch, launch_ros, launch_testing and ros2cli come with a ROS 2 install; they have
    no wheels on PyPI.
    """
    try:
        import launch_testing  # noqa: PLC0415
    except ImportError as exc:
        skip_or_fail(f'launch_testing (ROS 2 Jazzy) is not installed ({exc}): source '
                     f'/opt/ros/jazzy/setup.bash', 'WPFCBF_REQUIRE_LAUNCH')
    return launch_testing


_WORKSPACE: Dict[str, Path] = {}


def ros_workspace() -> Path:
    """
    Return the install prefix through which ``ros2`` and launch_ros find this package.

    Where the ament index has ``wpfcbf_ros`` already (a sourced workspace, as under
    ``colcon test``), its prefix. Otherwise a colcon workspace of this checkout is built here
    (``--symlink-install``, once per test session, removed at exit) and its prefix put first on
    ``AMENT_PREFIX_PATH``, for this process and the ones it starts. Skips without colcon (fails
    where WPFCBF_REQUIRE_LAUNCH=1).
    """
    if 'prefix' in _WORKSPACE:
        return _WORKSPACE['prefix']
    from ament_index_python.packages import (get_package_prefix,  # noqa: PLC0415
                                             PackageNotFoundError)
    try:
        _WORKSPACE['prefix'] = Path(get_package_prefix('wpfcbf_ros'))
        return _WORKSPACE['prefix']
    except (PackageNotFoundError, OSError):     # not indexed, or no AMENT_PREFIX_PATH at all
        pass
    colcon = shutil.which('colcon')
    if colcon is None:
        skip_or_fail('colcon is not installed (pip install colcon-common-extensions): '
                     'ros2 finds a package only in a colcon install', 'WPFCBF_REQUIRE_LAUNCH')
    root = Path(tempfile.mkdtemp(prefix='wpfcbf_ros-ws-'))
    atexit.register(shutil.rmtree, root, True)
    result = subprocess.run(
        [colcon, '--log-base', str(root / 'log'), 'build', '--symlink-install',
         '--base-paths', str(PACKAGE_ROOT), '--build-base', str(root / 'build'),
         '--install-base', str(root / 'install'), '--packages-select', 'wpfcbf_ros'],
        cwd=root, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        timeout=300, check=False)
    if result.returncode != 0:
        raise RuntimeError(f'colcon build failed:\n{result.stdout.decode(errors="replace")}')
    prefix = root / 'install' / 'wpfcbf_ros'
    os.environ['AMENT_PREFIX_PATH'] = os.pathsep.join(
        p for p in (str(prefix), os.environ.get('AMENT_PREFIX_PATH', '')) if p)
    _WORKSPACE['prefix'] = prefix
    return prefix


def rclpy_overrides(argv: Sequence[str],
                    nodes: Sequence[str]) -> Optional[Dict[str, Dict[str, object]]]:
    """
    Return the parameter overrides rcl gives each node of ``nodes`` from ``argv``.

    None where rcl refuses the command line (rclpy's ``init`` raises). Values are rclpy's
    (number arrays as lists), None for a parameter named without a value (NOT_SET): the node's
    raw overrides, which no public call shows for NOT_SET entries.
    """
    import rclpy  # noqa: PLC0415
    from rclpy.context import Context  # noqa: PLC0415

    context = Context()
    try:
        rclpy.init(args=list(argv), context=context)
    except RuntimeError:            # rclpy's RCLError
        return None
    try:
        out = {}
        for fqn in nodes:
            namespace, _, name = fqn.rpartition('/')
            node = rclpy.create_node(name, namespace=namespace or '/', context=context)
            out[fqn] = {key: (list(p.value) if isinstance(p.value, (list, tuple)) or
                              type(p.value).__name__ == 'array' else p.value)
                        for key, p in node._parameter_overrides.items()}
            node.destroy_node()
        return out
    finally:
        rclpy.shutdown(context=context)


def ros_command(executable: str, *ros_args: str) -> List[str]:
    """Return the command line of a package executable with ``--ros-args``."""
    return [*EXECUTABLE, executable, '--ros-args', *ros_args]


class Processes:
    """Processes a test started, each with its log; stopped by PID whatever happens."""

    def __init__(self, log_dir: Path) -> None:
        self.log_dir = Path(log_dir)
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.procs: Dict[str, subprocess.Popen] = {}

    def start(self, key: str, command: Sequence[str],
              env: Optional[Dict[str, str]] = None) -> subprocess.Popen:
        """Start ``command`` as ``key``, its output to ``<log_dir>/<key>.log``."""
        with self._path(key).open('wb') as out:
            proc = subprocess.Popen(list(command), stdin=subprocess.DEVNULL, stdout=out,
                                    stderr=subprocess.STDOUT, env=env or dict(os.environ))
        self.procs[key] = proc
        return proc

    def log(self, key: str) -> str:
        """Return what process ``key`` wrote."""
        return self._path(key).read_text(errors='replace')

    def _path(self, key: str) -> Path:
        return self.log_dir / (key.strip('/').replace('/', '_') + '.log')

    def signal(self, key: str, sig: int = signal.SIGINT, timeout: float = 15.0) -> int:
        """Send ``sig`` to process ``key`` and return its exit code."""
        proc = self.procs[key]
        if proc.poll() is None:
            proc.send_signal(sig)
        return proc.wait(timeout)

    def wait(self, key: str, timeout: float) -> Optional[int]:
        """Return the exit code of ``key`` once it exits within ``timeout`` s, else None."""
        try:
            return self.procs[key].wait(timeout)
        except subprocess.TimeoutExpired:
            return None

    def kill_all(self) -> None:
        """SIGKILL whatever is still running, by PID."""
        for proc in self.procs.values():
            if proc.poll() is None:
                proc.kill()
                proc.wait(10)


def catches_sigterm(pid: int) -> bool:
    """
    Return whether process ``pid`` has a SIGTERM handler (Linux ``/proc``).

    Python installs none; the package's entry points install theirs before anything else, so
    this tells that a node process has passed interpreter start-up.
    """
    try:
        status = Path(f'/proc/{pid}/status').read_text()
    except OSError:
        return False
    caught = next(line.split()[1] for line in status.splitlines() if line.startswith('SigCgt'))
    return bool(int(caught, 16) >> (signal.SIGTERM - 1) & 1)


def wait_for(predicate, timeout: float, step: float = 0.1) -> bool:
    """Poll ``predicate`` until it is true or ``timeout`` s pass; return its last value."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(step)
    return bool(predicate())


def spin_until(executor, predicate, timeout: float = 10.0) -> bool:
    """Spin ``executor`` until ``predicate`` is true or ``timeout`` s pass; return its value."""
    end = time.monotonic() + timeout
    while time.monotonic() < end and not predicate():
        executor.spin_once(timeout_sec=0.05)
    return bool(predicate())


def added(executor, node):
    """Add ``node`` to ``executor`` and return it."""
    executor.add_node(node)
    return node


def launch_command(spec, params_file: Path, folder: Path) -> List[str]:
    """Return the command of a fleet node as launch_ros starts it (``NodeLaunch.command``)."""
    return spec.command(params_file, folder)


def dds_command(kind: str, params_file: Path, name: Optional[str] = None) -> List[str]:
    """Return the command of one node over Cyclone DDS, on loopback."""
    cmd = [sys.executable, '-m', 'wpfcbf_ros', 'node', kind, '--transport', 'dds', '--params',
           str(params_file), '--loopback']
    return cmd + (['--name', name] if name else [])


class FleetListener:
    """An rclpy node that keeps ``/fleet/status`` and ``/fleet/events`` (and more, on demand)."""

    def __init__(self, rclpy, name: str = 'fleet_listener') -> None:
        from diagnostic_msgs.msg import DiagnosticStatus  # noqa: PLC0415
        self.rclpy = rclpy
        self.node = rclpy.create_node(name)
        self.statuses: list = []
        self.events: list = []
        self.node.create_subscription(DiagnosticStatus, '/fleet/status', self.statuses.append,
                                      10)
        self.node.create_subscription(DiagnosticStatus, '/fleet/events', self.events.append, 10)

    @property
    def all_converged(self) -> bool:
        """Return whether the supervisor has reported every robot converged."""
        return any(dict((kv.key, kv.value) for kv in s.values).get('all_converged') == 'true'
                   for s in self.statuses)

    @property
    def errors(self) -> list:
        """Return the collision and wall events (level ERROR)."""
        return [e for e in self.events if e.level == b'\x02']

    def spin_until(self, predicate, timeout: float) -> bool:
        """Spin until ``predicate()`` or ``timeout`` s."""
        end = time.monotonic() + timeout
        while time.monotonic() < end and not predicate():
            self.rclpy.spin_once(self.node, timeout_sec=0.05)
        return bool(predicate())

    def close(self) -> None:
        """Destroy the node."""
        self.node.destroy_node()


@contextlib.contextmanager
def converged_fleet(rclpy, plan, params_file: Path, folder: Path, timeout: float, watch: str):
    """
    Start the processes of ``plan`` and yield them once a listener saw every robot converged.

    On the way in: no listener error, and the supervisor exits 0 by itself
    (``shutdown_on_converged``). On the way out: every other process exits 0 on SIGINT, and no
    log holds a traceback. ``watch`` names the process whose log a failure shows.
    """
    procs = Processes(folder / 'logs')
    rclpy.init()
    listener = FleetListener(rclpy)
    try:
        for spec in plan:
            procs.start(spec.fqn, launch_command(spec, params_file, folder))
        assert listener.spin_until(lambda: listener.all_converged, timeout), \
            procs.log(watch)[-3000:]
        assert listener.errors == []
        assert procs.wait('/supervisor', 30) == 0, procs.log('/supervisor')[-3000:]
        yield procs
        codes = {spec.fqn: procs.signal(spec.fqn) for spec in plan
                 if spec.fqn != '/supervisor'}
        assert set(codes.values()) == {0}, codes
        assert not any('Traceback' in procs.log(spec.fqn) for spec in plan)
    finally:
        listener.close()
        rclpy.try_shutdown()
        procs.kill_all()
