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
The ``ros2`` command lines of the documentation, run as a user runs them.

Each command is read from ``docs/commands/``, the files the documentation shows, and run by
bash in a session of its own, as a terminal runs it; a Ctrl-C is SIGINT to that whole process
group, as a terminal sends it (so every node also gets the one ``ros2 launch`` forwards).
The package is found through a colcon workspace (``ros_support.ros_workspace``).
"""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest

from ament_support import PACKAGE_ROOT
from ros_support import require_launch, require_rclpy, ros_workspace, wait_for

require_rclpy()
require_launch()

pytestmark = pytest.mark.slow

COMMANDS = PACKAGE_ROOT / 'docs' / 'commands'
#: Every node of the six-robot case study.
FLEET = 8


def documented(name: str) -> str:
    """Return a command as the documentation prints it."""
    return (COMMANDS / name).read_text()


class Shell:
    """A documented command run by bash in its own session, its output kept in a file."""

    def __init__(self, command: str, folder: Path, name: str) -> None:
        self.path = folder / f'{name}.log'
        # The ros2 of this interpreter's environment, as an activated venv has it.
        env = dict(os.environ, PATH=os.pathsep.join((str(Path(sys.executable).parent),
                                                     os.environ.get('PATH', ''))))
        with self.path.open('wb') as out:
            self.proc = subprocess.Popen(['bash', '-c', command], cwd=folder, env=env,
                                         stdin=subprocess.DEVNULL, stdout=out,
                                         stderr=subprocess.STDOUT, start_new_session=True)

    @property
    def output(self) -> str:
        """Return what the command printed so far."""
        return self.path.read_text(errors='replace')

    def ctrl_c(self, times: int = 1, gap: float = 0.2) -> None:
        """Press Ctrl-C ``times`` times: SIGINT to the command's whole process group."""
        for _ in range(times):
            if self.proc.poll() is None:
                os.killpg(self.proc.pid, signal.SIGINT)
            time.sleep(gap)

    def wait(self, timeout: float) -> int:
        """Return the command's exit code (killing its group if it does not end in time)."""
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.kill()
            raise

    def stop_observer(self, timeout: float = 30.0) -> None:
        """
        Press Ctrl-C on an observer (``ros2 topic echo``); kill it if it has not ended in time.

        How ros2cli ends on Ctrl-C is its own: now and then it does not within 30 s on this
        machine, after the nodes it watched have all ended. The nodes are what the tests check.
        """
        self.ctrl_c()
        try:
            self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.kill()

    def kill(self) -> None:
        """SIGKILL whatever is left of the command's process group."""
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait(10)


@pytest.fixture
def shells(tmp_path):
    ros_workspace()
    started = []

    def start(name: str) -> Shell:
        shell = Shell(documented(name), tmp_path, f'{len(started)}_{Path(name).stem}')
        started.append(shell)
        return shell
    yield start
    for shell in started:
        shell.kill()
    # ros2 param and ros2 topic may have started the ros2 daemon of this domain: stop it.
    subprocess.run([str(Path(sys.executable).parent / 'ros2'), 'daemon', 'stop'],
                   stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, timeout=30, check=False)


def _converged(echo: Shell) -> bool:
    return "key: all_converged\n  value: 'true'" in echo.output


def _clean_exits(launch: Shell, count: int) -> None:
    log = launch.output
    assert log.count('process has finished cleanly') == count, log[-4000:]
    assert 'process has died' not in log and 'Traceback' not in log, log[-4000:]


@pytest.mark.parametrize('presses', [1, 3])
def test_ros2_launch_converges_and_ctrl_c_ends_every_node_with_0(shells, presses):
    """
    Once converged, Ctrl-C; three presses come while the robots still drive.

    The three come within 40 ms, while the nodes stop (a node ends about 0.1 s after its
    signal): a press after the last node has ended reaches ``ros2 launch`` as it exits, and
    launch's own clean-up then ends with the signal's exit code (-2), which is not the nodes'.
    """
    launch = shells('launch_case_study.sh')
    echo = shells('topic_echo_status.sh')

    def driving() -> bool:
        return "key: all_converged\n  value: 'false'" in echo.output and \
            all(f'FCBF controller for robot_{i}' in launch.output for i in range(1, 7))
    ready = (lambda: _converged(echo)) if presses == 1 else driving
    assert wait_for(ready, 240, step=0.5), launch.output[-4000:]
    assert 'rejected input' not in launch.output, launch.output
    launch.ctrl_c(presses, gap=0.02)
    assert launch.wait(90) == 0, launch.output[-4000:]
    _clean_exits(launch, FLEET)
    echo.stop_observer()


@pytest.mark.parametrize('name, nodes', [('launch_three_robots.sh', 5),
                                         ('launch_own_params_file.sh', FLEET)])
def test_ros2_launch_with_the_documented_arguments_converges_and_exits_0(shells, name, nodes):
    launch = shells(name)
    assert launch.wait(240) == 0, launch.output[-4000:]
    assert 'every robot converged' in launch.output, launch.output[-4000:]
    _clean_exits(launch, nodes)


@pytest.mark.parametrize('name, controllers', [
    ('launch_managed.sh', [f'robot_{i}.controller' for i in range(1, 7)]),
    ('launch_managed_fleet.sh', ['fleet_controller'])])
def test_ros2_launch_managed_brings_every_node_up_through_configure_and_activate(
        shells, name, controllers):
    launch = shells(name)
    assert launch.wait(240) == 0, launch.output[-4000:]
    log = launch.output
    for node in ('unicycle_sim', 'supervisor', *controllers):
        assert f'[{node}]: configured (inactive)' in log and f'[{node}]: active' in log, \
            (node, log[-4000:])
    assert 'Failed to make transition' not in log and 'every robot converged' in log, log[-4000:]
    _clean_exits(launch, 2 + len(controllers))


@pytest.mark.parametrize('name, neighbours', [('launch_robot.sh', 2),
                                              ('launch_robot_alone.sh', 0)])
def test_ros2_launch_of_one_robot_starts_its_controller(shells, name, neighbours):
    launch = shells(name)
    up = f'FCBF controller for robot_1: {neighbours} neighbours'
    assert wait_for(lambda: up in launch.output, 90), launch.output
    launch.ctrl_c()
    assert launch.wait(60) == 0, launch.output
    _clean_exits(launch, 1)


def _until_found(start, timeout: float = 60.0) -> 'Shell':
    """
    Run a ros2 param command again while it says 'Node not found', as a user would.

    A new node, or the ros2 daemon that the first command starts, can take a while to discover
    the graph; until then the command fails with that message.
    """
    end = time.monotonic() + timeout
    while True:
        shell = start()
        if shell.wait(60) == 0 or 'Node not found' not in shell.output or \
                time.monotonic() > end:
            return shell
        time.sleep(1)


def test_ros2_run_of_a_managed_controller_as_documented_follows_its_lifecycle(shells):
    from geometry_msgs.msg import Twist  # noqa: PLC0415
    from lifecycle_msgs.msg import Transition  # noqa: PLC0415
    from lifecycle_msgs.srv import ChangeState  # noqa: PLC0415

    controller = shells('run_controller_managed.sh')
    rclpy = require_rclpy()
    rclpy.init()
    node = rclpy.create_node('lifecycle_client')
    commands: list = []
    node.create_subscription(Twist, '/robot_1/cmd_vel', commands.append, 10)
    client = node.create_client(ChangeState, '/robot_1/controller/change_state')

    def change(transition: int) -> bool:
        request = ChangeState.Request()
        request.transition.id = transition
        future = client.call_async(request)
        rclpy.spin_until_future_complete(node, future, timeout_sec=30)
        return future.result().success
    try:
        assert client.wait_for_service(timeout_sec=90), controller.output
        assert commands == [] and 'FCBF controller' not in controller.output
        assert change(Transition.TRANSITION_CONFIGURE), controller.output
        assert 'FCBF controller for robot_1: 2 neighbours' in controller.output
        assert change(Transition.TRANSITION_ACTIVATE), controller.output
        end = time.monotonic() + 30
        while len(commands) < 10 and time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.1)
        assert len(commands) >= 10, controller.output   # zero commands: no odometry yet
        assert change(Transition.TRANSITION_DEACTIVATE), controller.output
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    controller.ctrl_c()
    assert controller.wait(30) == 0, controller.output
    assert 'inactive: stopped' in controller.output and 'Traceback' not in controller.output


def test_ros2_run_and_ros2_param_as_documented(shells, tmp_path):
    controller = shells('run_controller.sh')
    assert wait_for(lambda: 'FCBF controller for robot_1: 2 neighbours' in controller.output,
                    90), controller.output
    get = _until_found(lambda: shells('param_get.sh'))
    assert get.proc.returncode == 0 and 'Double value is: 30.0' in get.output, get.output
    accepted = _until_found(lambda: shells('param_set.sh'))
    assert accepted.proc.returncode == 0 and 'Set parameter successful' in accepted.output, \
        accepted.output
    rejected = _until_found(lambda: shells('param_set_rejected.sh'))
    assert 'Setting parameter failed' in rejected.output and 'fcbf.rho' in rejected.output, \
        rejected.output
    kept = _until_found(lambda: Shell('ros2 param get /robot_1/controller fcbf.rho', tmp_path,
                                      'kept'))
    assert kept.proc.returncode == 0 and 'Double value is: 0.5' in kept.output, kept.output
    controller.ctrl_c()
    assert controller.wait(30) == 0, controller.output


def test_a_documented_qos_override_and_diagnostics_through_ros2(shells):
    controller = shells('run_controller_qos_override.sh')
    assert wait_for(lambda: 'FCBF controller for robot_1' in controller.output, 90), \
        controller.output
    get = _until_found(lambda: shells('param_get_qos_override.sh'))
    assert get.proc.returncode == 0 and 'String value is: reliable' in get.output, get.output
    echo = shells('topic_echo_diagnostics.sh')
    assert wait_for(lambda: "name: '/robot_1/controller: control'" in echo.output and
                    'no odometry of its own yet' in echo.output, 60), echo.output
    echo.stop_observer()
    controller.ctrl_c()
    assert controller.wait(30) == 0, controller.output
    assert 'Traceback' not in controller.output


def test_ros2_launch_of_a_fleet_description_converges_and_exits_0(shells):
    launch = shells('launch_fleet_description.sh')
    assert launch.wait(240) == 0, launch.output[-4000:]
    assert 'every robot converged' in launch.output, launch.output[-4000:]
    _clean_exits(launch, 5)


def test_ros2_launch_of_the_fleet_controller_on_fleet_poses_converges_and_exits_0(shells):
    launch = shells('launch_fleet_poses.sh')
    assert launch.wait(240) == 0, launch.output[-4000:]
    log = launch.output
    assert 'every robot converged' in log, log[-4000:]
    assert all(f'FCBF controller for robot_{i}' in log for i in (1, 2, 3)), log[-4000:]
    assert log.count('poses from /fleet/poses') == 3, log[-4000:]
    _clean_exits(launch, 3)


#: The description of docs/tutorials/real-robots.md: two bases behind diff_drive_controller.
REAL_ROBOTS = """\
cmd_vel_stamped: true
robots:
  - name: robot_1
    initial_pose: [0.78, -0.56, -1.54]
    odom_topic: diff_drive_controller/odom
    cmd_vel_topic: diff_drive_controller/cmd_vel
  - name: robot_2
    initial_pose: [-0.78, -0.56, 1.84]
    odom_topic: diff_drive_controller/odom
    cmd_vel_topic: diff_drive_controller/cmd_vel
    overrides: {safety.gamma: 3.0}
"""


class FakeBases:
    """
    Two diff-drive bases as the test stands them in: odometry out, TwistStamped commands in.

    Each integrates the unicycle with its last command at 30 Hz and publishes nav_msgs/Odometry
    on ``/<robot>/diff_drive_controller/odom`` (frame ``<robot>/odom``), stamped by the wall
    clock, in the world frame the description's initial poses are given in.
    """

    def __init__(self, executor, poses) -> None:
        from geometry_msgs.msg import TwistStamped  # noqa: PLC0415
        from nav_msgs.msg import Odometry  # noqa: PLC0415
        import rclpy  # noqa: PLC0415
        self.node = rclpy.create_node('fake_bases')
        executor.add_node(self.node)
        self.Odometry = Odometry
        self.poses = {name: list(pose) for name, pose in poses.items()}
        self.commands = {name: [] for name in poses}
        self.odom = {name: self.node.create_publisher(
            Odometry, f'/{name}/diff_drive_controller/odom', 10) for name in poses}
        for name in poses:
            self.node.create_subscription(
                TwistStamped, f'/{name}/diff_drive_controller/cmd_vel',
                lambda msg, name=name: self.commands[name].append(
                    (time.time(), msg)), 10)
        self.node.create_timer(1 / 30, self._step)

    def _step(self) -> None:
        import math  # noqa: PLC0415
        now = self.node.get_clock().now().to_msg()
        for name, pose in self.poses.items():
            if self.commands[name]:
                cmd = self.commands[name][-1][1].twist
                pose[0] += cmd.linear.x * math.cos(pose[2]) / 30
                pose[1] += cmd.linear.x * math.sin(pose[2]) / 30
                pose[2] += cmd.angular.z / 30
            msg = self.Odometry()
            msg.header.stamp = now
            msg.header.frame_id = f'{name}/odom'
            msg.child_frame_id = f'{name}/base_link'
            msg.pose.pose.position.x, msg.pose.pose.position.y = pose[0], pose[1]
            msg.pose.pose.orientation.z = math.sin(pose[2] / 2)
            msg.pose.pose.orientation.w = math.cos(pose[2] / 2)
            self.odom[name].publish(msg)


@pytest.mark.parametrize('controllers', ['per_robot', 'fleet'])
def test_ros2_launch_of_real_robots_drives_fake_bases_on_wall_time(executor, tmp_path,
                                                                   controllers):
    ros_workspace()
    (tmp_path / 'my_robots.fleet.yaml').write_text(REAL_ROBOTS)
    bases = FakeBases(executor, {'robot_1': (0.78, -0.56, -1.54),
                                 'robot_2': (-0.78, -0.56, 1.84)})
    command = documented('launch_real_robots.sh').strip()
    launch = Shell(f'{command} controllers:={controllers}', tmp_path, 'real')
    try:
        def moving() -> bool:
            executor.spin_once(timeout_sec=0.05)
            return all(sum(abs(m.twist.linear.x) > 1e-3 for _, m in c) >= 30
                       for c in bases.commands.values())
        assert wait_for(moving, 90, step=0.0), launch.output[-4000:]
        node = bases.node
        # no simulator: nothing on /clock, nothing on the default topics, nobody on sim time
        assert node.count_publishers('/clock') == 0 and node.count_subscribers('/clock') == 0
        for name, received in bases.commands.items():
            assert node.count_publishers(f'/{name}/odom') == 0
            assert node.count_subscribers(f'/{name}/cmd_vel') == 0
            # every controller takes every robot's odometry from its base's topic
            assert node.count_subscribers(f'/{name}/diff_drive_controller/odom') >= 2
            for arrived, msg in received[-30:]:
                stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
                assert abs(stamp - arrived) < 1.0, (name, stamp, arrived)
                assert msg.header.frame_id == f'{name}/base_link'
        assert abs(bases.poses['robot_1'][1] + 0.56) + abs(bases.poses['robot_2'][1] + 0.56) \
            > 0.01, bases.poses
    finally:
        launch.ctrl_c()
        code = launch.wait(60)
    assert code == 0, launch.output[-4000:]
    _clean_exits(launch, 3 if controllers == 'per_robot' else 2)


def test_ros2_launch_of_the_real_robots_description_in_simulation_converges(executor, tmp_path):
    ros_workspace()
    (tmp_path / 'my_robots.fleet.yaml').write_text(REAL_ROBOTS)
    import rclpy  # noqa: PLC0415
    node = rclpy.create_node('graph_watch')
    executor.add_node(node)
    command = documented('launch_real_robots.sh').strip().replace('sim:=false', 'sim:=true')
    launch = Shell(f'{command} shutdown_on_converged:=true', tmp_path, 'simulated')

    def on_the_base_topics() -> bool:
        executor.spin_once(timeout_sec=0.05)
        return all(node.count_publishers(f'/{r}/diff_drive_controller/odom') == 1 and
                   node.count_subscribers(f'/{r}/diff_drive_controller/cmd_vel') == 1
                   for r in ('robot_1', 'robot_2'))
    # the simulator stands in for the bases on their topics, and nobody uses the default ones
    assert wait_for(on_the_base_topics, 90, step=0.0), launch.output[-4000:]
    assert node.count_publishers('/robot_1/odom') == 0
    assert node.count_subscribers('/robot_2/cmd_vel') == 0
    assert launch.wait(240) == 0, launch.output[-4000:]
    assert 'every robot converged' in launch.output, launch.output[-4000:]
    _clean_exits(launch, 4)
