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

import subprocess
import sys
import textwrap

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
