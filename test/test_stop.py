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

"""A stop that hangs says where and exits with code 1, before ros2 launch would kill the node."""

import signal
import subprocess
import sys
import textwrap

import pytest

SCRIPT = textwrap.dedent("""
    import os, signal, time
    from wpfcbf_ros.ros import stop
    stop.STOP_DEADLINE = {deadline}
    stop.install()
    stop.running()
    os.kill(os.getpid(), signal.SIGINT)
    assert stop.requested()
    time.sleep({stuck})
""")


def _stop(deadline: float, stuck: float) -> subprocess.CompletedProcess:
    """Run a process that asks itself to stop, then takes ``stuck`` s more to end."""
    return subprocess.run([sys.executable, '-c', SCRIPT.format(deadline=deadline, stuck=stuck)],
                          check=False, capture_output=True, text=True, timeout=60)


def test_a_stop_stuck_past_the_deadline_prints_every_thread_and_exits_1():
    proc = _stop(deadline=0.5, stuck=30.0)
    assert proc.returncode == 1
    assert 'Timeout (0:00:00.500000)!' in proc.stderr
    stuck_line = SCRIPT.splitlines().index('time.sleep({stuck})') + 1
    assert 'most recent call first' in proc.stderr
    assert f'File "<string>", line {stuck_line} in <module>' in proc.stderr


def test_a_stop_within_the_deadline_exits_0_and_prints_nothing():
    proc = _stop(deadline=5.0, stuck=0.5)
    assert proc.returncode == 0
    assert proc.stderr == ''


#: The main thread blocks in C with the GIL released and never returns to Python code, as in a
#: wait of the middleware: a mutex it already holds, locked again through ctypes.
STUCK_IN_C = textwrap.dedent("""
    import ctypes
    from wpfcbf_ros.ros import stop
    stop.STOP_DEADLINE = 0.5
    stop.install()
    stop.running()
    libc = ctypes.CDLL(None)
    mutex = ctypes.create_string_buffer(64)
    libc.pthread_mutex_lock(mutex)
    print('stuck', flush=True)
    libc.pthread_mutex_lock(mutex)
""")


@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='a zeroed glibc mutex')
def test_a_main_thread_stuck_in_c_is_reported_and_exits_1():
    proc = subprocess.Popen([sys.executable, '-c', STUCK_IN_C], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline() == 'stuck\n'
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=30)
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == 1, stderr
    assert 'Timeout (0:00:00.500000)!' in stderr
    stuck_line = len(STUCK_IN_C.splitlines())
    assert f'File "<string>", line {stuck_line} in <module>' in stderr, stderr


#: An executable whose node ends as ``ENDING`` says, in a process whose teardown would hang (an
#: exit handler standing in for the middleware's): it must end at once, its output written.
EXECUTABLE = textwrap.dedent("""
    import atexit, sys, time, types
    from wpfcbf_ros.ros import entry
    atexit.register(time.sleep, 60)
    node = types.ModuleType('a_node')
    def main():
        print('last words', end='')
        {ending}
    node.main = main
    sys.modules['a_node'] = node
    entry.EXECUTABLES['a_node'] = 'a_node'
    entry.run_executable('a_node')
""")


@pytest.mark.parametrize('ending, code, stderr', [
    ('return', 0, ''),
    ('raise SystemExit(3)', 3, ''),
    ("raise SystemExit('a_node: error: no robots')", 1, 'a_node: error: no robots\n'),
    ("raise RuntimeError('boom')", 1, 'RuntimeError: boom\n'),
])
def test_an_executable_ends_with_its_code_without_the_teardown(ending, code, stderr):
    proc = subprocess.run([sys.executable, '-c', EXECUTABLE.format(ending=ending)],
                          check=False, capture_output=True, text=True, timeout=30)
    assert (proc.returncode, proc.stdout) == (code, 'last words'), proc.stderr
    assert proc.stderr.endswith(stderr)
    assert ('Traceback' in proc.stderr) == ending.startswith('raise RuntimeError')


#: A teardown in an executable's process (``own``) or not; ``body`` is what the teardown does.
TEARDOWN = textwrap.dedent("""
    import ctypes, sys, time
    from wpfcbf_ros.ros import stop
    stop.install(own_process={own})
    mutex = ctypes.create_string_buffer(64)
    lock_holding_the_gil = ctypes.PyDLL(None).pthread_mutex_lock
    with stop.teardown(0.5):
        {body}
    time.sleep(1.0)
    print('after the teardown', flush=True)
    sys.exit(3)
""")
#: Stuck in C for good with the GIL held, as a middleware call that never returns.
STUCK_HOLDING_THE_GIL = 'lock_holding_the_gil(mutex); lock_holding_the_gil(mutex)'


@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='a POSIX timer, a glibc mutex')
@pytest.mark.parametrize('own, body, code, printed', [
    (True, STUCK_HOLDING_THE_GIL, 0, ''),
    (True, 'time.sleep(0.1)', 3, 'after the teardown\n'),
    (False, 'time.sleep(1.0)', 3, 'after the teardown\n'),
])
def test_a_teardown_past_its_deadline_ends_an_executable_with_0(own, body, code, printed):
    """Bounded only in an executable's own process; a teardown in time cancels the bound."""
    proc = subprocess.run([sys.executable, '-c', TEARDOWN.format(own=own, body=body)],
                          check=False, capture_output=True, text=True, timeout=30)
    assert (proc.returncode, proc.stdout) == (code, printed), proc.stderr
