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

"""The supervisor's markers: G's boundary, the robots' virtual points and headings; RViz."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from wpfcbf_ros.control.controller import barrier_from_parameters
from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.runs.config import load_fleet_config
from wpfcbf_ros.runs.run import run_fleet
from wpfcbf_ros.nodes.bus import InProcessBus
from wpfcbf_ros.nodes.supervisor import SupervisorLogic
from wpfcbf_ros.params.views import Barrier
from wpfcbf_ros.nodes.markers import boundary_points, STAGE_COLOURS
from wpfcbf_ros.nodes.messages import (ControllerStatus, FleetPoses, MarkerArray,
                                       Odometry)
from wpfcbf_ros.nodes.topics import FLEET_POSES_TOPIC, MARKERS_TOPIC

ROOT = Path(__file__).resolve().parents[1]
CONFIG = load_fleet_config(None)


@pytest.mark.parametrize('kappa, p', [(1.22, 4), (-1.22, 4), (2.0, 2), (0.8, 6)])
def test_boundary_points_are_on_the_level_set_omega_equals_abs_kappa(kappa, p):
    barrier = barrier_from_parameters(Barrier.from_values(
        dict(CONFIG.supervisor, **{'barrier.kappa': kappa, 'barrier.p': p})))
    points = boundary_points(barrier)
    omega = barrier.omega(points[:, 0], points[:, 1])
    np.testing.assert_allclose(omega, abs(kappa), atol=1e-9)
    np.testing.assert_array_equal(points[0], points[-1])
    # consecutive points are close: the strip goes round G without jumps
    assert np.hypot(*np.diff(points, axis=0).T).max() < 0.05


def markers_of(supervisor, now=1.0):
    (topic, markers), = supervisor.markers_callback(now)
    assert topic == MARKERS_TOPIC and isinstance(markers, MarkerArray)
    return {(m.ns, m.id): m for m in markers.markers}


def test_supervisor_markers_follow_odometry_and_status():
    supervisor = SupervisorLogic(CONFIG.supervisor)
    handlers = supervisor.subscriptions()
    odom = Odometry(0.5, 0.78, -0.56, -1.54)
    handlers['/robot_1/odom'](odom, 0.5)
    handlers['/robot_1/fcbf_status'](ControllerStatus(0.5, 'robot_1', 'nominal', -0.3, 1.0,
                                                      'optimal', 0.0, 0.0, -0.9), 0.5)
    markers = markers_of(supervisor)
    arm = CONFIG.supervisor["nid.l"]
    point = markers[('virtual_point', 0)]
    assert (point.x, point.y) == pytest.approx((0.78 + arm * math.cos(-1.54),
                                                -0.56 + arm * math.sin(-1.54)))
    disc = markers[('safety_disc', 0)]
    assert disc.kind == 'cylinder' and disc.scale[0] == CONFIG.supervisor['safety.distance']
    assert markers[('heading', 0)].yaw == -1.54
    assert markers[('desired_heading', 0)].yaw == -0.9
    stage = markers[('stage', 0)]
    assert stage.text == 'robot_1: nominal' and stage.color == STAGE_COLOURS['nominal']
    assert markers[('boundary', 0)].kind == 'line_strip'
    # robots not heard from yet are not drawn
    assert not any(key[1] == 1 for key in markers)


def test_markers_hz_zero_publishes_nothing_and_subscribes_to_no_odometry():
    supervisor = SupervisorLogic(dict(CONFIG.supervisor, markers_hz=0.0))
    assert len(supervisor.timers()) == 1
    assert MARKERS_TOPIC not in supervisor.publications()
    assert not any(t.endswith('/odom') for t in supervisor.subscriptions())
    assert supervisor.markers_callback(1.0) == []
    with pytest.raises(ParameterError, match='markers_hz'):
        SupervisorLogic(dict(CONFIG.supervisor, markers_hz=-1.0))


def test_with_pose_source_fleet_poses_the_markers_come_from_one_message():
    robots = CONFIG.supervisor['robots']
    poses = [Odometry(0.5, 0.1 * i, -0.2 * i, 0.3 * i) for i in range(len(robots))]
    by_odometry = SupervisorLogic(CONFIG.supervisor)
    for robot, odom in zip(robots, poses, strict=True):
        by_odometry.subscriptions()[f'/{robot}/odom'](odom, 0.5)
    by_fleet = SupervisorLogic(dict(CONFIG.supervisor, pose_source='fleet_poses'))
    handlers = by_fleet.subscriptions()
    assert FLEET_POSES_TOPIC in handlers and not any(t.endswith('/odom') for t in handlers)
    handlers[FLEET_POSES_TOPIC](FleetPoses(0.5, tuple(poses)), 0.5)
    assert markers_of(by_fleet) == markers_of(by_odometry)
    handlers[FLEET_POSES_TOPIC](FleetPoses(0.6, tuple(poses[1:])), 0.6)   # one pose short
    assert markers_of(by_fleet) == markers_of(by_odometry)
    assert sum(by_fleet.rejected.values()) == 1
    off = SupervisorLogic(dict(CONFIG.supervisor, pose_source='fleet_poses', markers_hz=0.0))
    assert FLEET_POSES_TOPIC not in off.subscriptions()      # nothing reads the poses


def test_case_study_publishes_markers_at_markers_hz_without_changing_the_run():
    seen = []
    bus_add = InProcessBus.add

    def add(bus, node):
        bus_add(bus, node)
        if isinstance(node, SupervisorLogic):
            bus.subscribe(MARKERS_TOPIC, lambda msg, now: seen.append(msg) or [])

    InProcessBus.add = add
    try:
        run = run_fleet(CONFIG, 3.0)
    finally:
        InProcessBus.add = bus_add
    assert [m.stamp for m in seen] == pytest.approx([0.5 * k for k in range(1, 7)])
    last = {(m.ns, m.id): m for m in seen[-1].markers}
    for index, robot in enumerate(CONFIG.robots):
        odom = run.recorder.odometry[robot]
        arm = CONFIG.controllers[robot]["nid.l"]
        point = last[('virtual_point', index)]
        # the simulator steps every 0.033 s: the markers at 3.0 s drew the pose of 2.97 s
        assert math.hypot(point.x - odom.x - arm * math.cos(odom.phi),
                          point.y - odom.y - arm * math.sin(odom.phi)) < 0.01
    off = run_fleet(CONFIG.__class__(CONFIG.source, CONFIG.simulator,
                                     dict(CONFIG.supervisor, markers_hz=0.0),
                                     CONFIG.controllers), 3.0)
    assert off.recorder.rows == run.recorder.rows


def test_rviz_config_shows_the_markers_and_odometry_in_frame_odom():
    config = yaml.safe_load((ROOT / 'config' / 'fleet.rviz').read_text())
    manager = config['Visualization Manager']
    assert manager['Global Options']['Fixed Frame'] == 'odom'
    displays = {d['Class']: d for d in manager['Displays']}
    assert displays['rviz_default_plugins/MarkerArray']['Topic']['Value'] == MARKERS_TOPIC
    odometry = [d['Topic']['Value'] for d in manager['Displays']
                if d['Class'] == 'rviz_default_plugins/Odometry']
    assert odometry == [f'/{r}/odom' for r in CONFIG.robots]
    assert all(d['Topic']['Reliability Policy'] == 'Best Effort' for d in manager['Displays']
               if d['Class'] == 'rviz_default_plugins/Odometry')
