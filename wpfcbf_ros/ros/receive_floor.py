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
The CPU that rclpy and the middleware take to hand one odometry message to a Python callback.

``python -m wpfcbf_ros.ros.receive_floor --topics 19 --seconds 10`` starts a publisher process
that writes a robot's odometry, as the simulator's bytes, on each of ``--topics`` topics at
:data:`RATE_HZ` (the case study's control rate), in one burst per tick as the simulator does;
this process subscribes to them raw, with the executor the nodes use, and a callback that only
counts. It prints one JSON line: the messages received and this process's CPU, all its threads,
per message. That is the floor under a per-robot controller on odometry, which receives its N - 1
neighbours' messages with every command.
"""

import argparse
import json
import os
import subprocess
import sys
import time
from typing import Any, Dict, List

import rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from wpfcbf_ros.nodes.cdr_writer import odometry_cdr
from wpfcbf_ros.nodes.messages import Odometry
from wpfcbf_ros.nodes.topics import route
from wpfcbf_ros.ros.conversions import message_class, qos_profile
from wpfcbf_ros.ros.executor import make_executor

__all__ = ['RATE_HZ', 'receive_floor']

#: Publications per second on each topic.
RATE_HZ = 30.0
#: Before counting: time for the endpoints to match and the first messages to flow (s).
SETTLE = 3.0
#: The namespace of the topics, apart from any fleet's.
NAMESPACE = 'wpfcbf_receive_floor'


def _topics(count: int) -> List[str]:
    return [f'/{NAMESPACE}/robot_{i + 1}/odom' for i in range(count)]


def _endpoint_args(topic: str) -> Dict[str, Any]:
    """Return the type and QoS of a robot's odometry, as the nodes give them, on ``topic``."""
    odometry = route('/robot_1/odom')
    return {'msg_type': message_class(odometry.ros_type()), 'topic': topic,
            'qos_profile': qos_profile(odometry.spec.qos)}


def _publish(count: int, seconds: float) -> None:
    """Publish on ``count`` topics at :data:`RATE_HZ` for ``seconds`` (the child process)."""
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = Node('receive_floor_publisher')
    topics = _topics(count)
    publishers = [node.create_publisher(**_endpoint_args(t)) for t in topics]
    data = [odometry_cdr(Odometry(0.0, float(i), 0.0, 0.0), f'robot_{i + 1}')
            for i in range(count)]
    tick = time.monotonic()
    end = tick + seconds
    while tick < end:
        for publisher, message in zip(publishers, data, strict=True):
            publisher.publish(message)
        tick += 1.0 / RATE_HZ
        time.sleep(max(0.0, tick - time.monotonic()))
    node.destroy_node()
    rclpy.try_shutdown()


def receive_floor(topics: int, seconds: float, executor: str = 'events') -> Dict[str, Any]:
    """Return the messages received in ``seconds`` and the CPU per message (µs)."""
    child = subprocess.Popen([sys.executable, '-m', 'wpfcbf_ros.ros.receive_floor', '--publish',
                              '--topics', str(topics), '--seconds', str(2 * SETTLE + seconds)])
    try:
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
        node = Node('receive_floor')
        node.declare_parameter('executor', executor)
        count = [0]

        def callback(data: bytes) -> None:
            count[0] += 1
        for topic in _topics(topics):
            node.create_subscription(callback=callback, raw=True, **_endpoint_args(topic))
        spinner = make_executor(node)
        spinner.add_node(node)
        start = time.monotonic() + SETTLE
        while time.monotonic() < start:
            spinner.spin_once(timeout_sec=0.05)
        before, received, wall = os.times(), count[0], time.monotonic()
        while time.monotonic() < wall + seconds:
            spinner.spin_once(timeout_sec=0.05)
        after, wall = os.times(), time.monotonic() - wall
        received = count[0] - received
        spinner.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    finally:
        child.terminate()
        child.wait(30)
    cpu = (after.user - before.user) + (after.system - before.system)
    return {'topics': topics, 'executor': executor, 'seconds': wall,
            'messages_per_s': received / wall,
            'cpu_us_per_message': 1e6 * cpu / max(received, 1)}


def main() -> None:
    """Print the figures of one run as a JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--topics', type=int, default=19)
    parser.add_argument('--seconds', type=float, default=10.0)
    parser.add_argument('--executor', choices=('events', 'single_threaded'), default='events')
    parser.add_argument('--publish', action='store_true', help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.publish:
        _publish(args.topics, args.seconds)
    else:
        print(json.dumps(receive_floor(args.topics, args.seconds, args.executor)))


if __name__ == '__main__':
    main()
