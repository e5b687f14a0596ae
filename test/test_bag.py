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
Bags of a run (``--bag``) and metrics from bags (``wpfcbf report``), read back with rosbags.

Where rclpy is installed, each recorded message is also deserialised by rclpy itself.
"""

import importlib
import json
import math
from pathlib import Path

import pytest

from dds_support import require
from ros_support import require_rclpy

rosbag2 = require('rosbags.rosbag2')

from wpfcbf_ros.cli.main import main  # noqa: E402
from wpfcbf_ros.nodes import ControllerLogic, SimulatorLogic, SupervisorLogic  # noqa: E402
from wpfcbf_ros.nodes.messages import Admission  # noqa: E402
from wpfcbf_ros.runs.bag import (bag_topics, BagWriter, decode, read_bag, STORE,  # noqa: E402
                                 topic_type)
from wpfcbf_ros.runs.config import default_params_file, load_fleet_config  # noqa: E402
from wpfcbf_ros.runs.run import run_fleet  # noqa: E402

CONFIG = load_fleet_config(None)
PER_ROBOT = ('odom', 'cmd_vel', 'fcbf_status', 'controller/parameter_requests')
FLEET_TOPICS = {'/fleet/status': 'diagnostic_msgs/msg/DiagnosticStatus',
                '/fleet/events': 'diagnostic_msgs/msg/DiagnosticStatus',
                '/clock': 'rosgraph_msgs/msg/Clock',
                '/fleet/markers': 'visualization_msgs/msg/MarkerArray',
                '/fleet/poses': 'geometry_msgs/msg/PoseArray'}


@pytest.fixture(scope='module')
def case_study(tmp_path_factory):
    """Run the case study with --bag, then report its bag."""
    root = tmp_path_factory.mktemp('case_study')
    assert main(['case-study', '--out', str(root / 'run'), '--bag', str(root / 'bag'),
                 '--no-plot']) == 0
    assert main(['report', '--bag', str(root / 'bag'), '--out', str(root / 'report')]) == 0
    return root


@pytest.mark.slow
def test_the_bag_has_every_topic_with_its_jazzy_type_and_qos(case_study):
    with rosbag2.Reader(case_study / 'bag') as reader:
        topics = {c.topic: c for c in reader.connections}
        expected = {f'/{r}/{t}': topic_type(f'/{r}/{t}') for r in CONFIG.robots
                    for t in PER_ROBOT}
        expected.update(FLEET_TOPICS)
        assert {t: c.msgtype for t, c in topics.items()} == expected
        assert {c.msgtype: c.digest for c in topics.values()} == {
            c.msgtype: STORE.hash_rihs01(c.msgtype) for c in topics.values()}
        for c in topics.values():
            qos, = c.ext.offered_qos_profiles
            assert (qos.reliability.name, qos.history.name, qos.depth, qos.durability.name) == \
                ('RELIABLE', 'KEEP_LAST', 10, 'VOLATILE')
        assert topics['/robot_1/odom'].msgcount > 600
        assert topics['/fleet/markers'].msgcount == pytest.approx(2 * 21, abs=1)
        assert topics['/robot_1/controller/parameter_requests'].msgcount >= 1
        # publication stamps: odometry is recorded when the simulator publishes it
        for connection, timestamp, data in reader.messages(connections=[topics['/robot_2/odom']]):
            msg = STORE.deserialize_cdr(data, connection.msgtype)
            assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == timestamp
    metadata = (case_study / 'bag' / 'metadata.yaml').read_text()
    assert 'storage_identifier: mcap' in metadata


def test_the_report_of_a_case_study_bag_has_the_case_study_metrics(case_study):
    run = json.loads((case_study / 'run' / 'metrics.json').read_text())
    report = json.loads((case_study / 'report' / 'metrics.json').read_text())
    assert report.pop('missing') == {'fleet.wall_time': "the run's wall clock, not in a bag"}
    del run['fleet']['wall_time']
    assert _close(report, run)
    rows = (case_study / 'report' / 'trajectories.csv').read_text().splitlines()
    assert rows == (case_study / 'run' / 'trajectories.csv').read_text().splitlines()


def _close(a, b):
    """Return whether two metrics trees are equal, floats to 1e-9."""
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_close(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and isinstance(b, float):
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9)
    return a == b


def copy_topics(source: Path, target: Path, keep) -> None:
    """Copy the topics ``keep(topic)`` of a bag into a new one, as a smaller recording would."""
    with rosbag2.Reader(source) as reader, rosbag2.Writer(
            target, version=9, storage_plugin=rosbag2.StoragePlugin.MCAP) as writer:
        chosen = [c for c in reader.connections if keep(c.topic)]
        out = {c.id: writer.add_connection(c.topic, c.msgtype, typestore=STORE,
                                           offered_qos_profiles=c.ext.offered_qos_profiles)
               for c in chosen}
        for connection, timestamp, data in reader.messages(connections=chosen):
            writer.write(out[connection.id], timestamp, data)


@pytest.mark.slow
def test_a_bag_of_odometry_and_commands_names_what_it_cannot_give(case_study, tmp_path):
    copy_topics(case_study / 'bag', tmp_path / 'robot_bag',
                lambda t: t.endswith('/odom') or t.endswith('/cmd_vel'))
    assert main(['report', '--bag', str(tmp_path / 'robot_bag'), '--out',
                 str(tmp_path / 'report')]) == 0
    report = json.loads((tmp_path / 'report' / 'metrics.json').read_text())
    run = json.loads((case_study / 'run' / 'metrics.json').read_text())
    missing = report['missing']
    assert missing['fleet.qp_status_counts'] == '/robot_1/fcbf_status'
    assert missing['fleet.collisions'] == '/fleet/events'
    assert '/robot_1/fcbf_status' in missing['robots.converge_time']
    assert set(report['fleet']) == {'min_pair_distance', 'sim_time'}
    assert report['fleet']['min_pair_distance'] == pytest.approx(
        run['fleet']['min_pair_distance'], abs=1e-9)
    for got, ran in zip(report['robots'], run['robots'], strict=True):
        assert set(got) == {'name', 'heading_bound', 'final_pose', 'heading_error'}
        assert got['final_pose'] == pytest.approx(ran['final_pose'], abs=1e-9)
        # phi_term evaluated from the odometry, as the controller does (mode gradient)
        assert got['heading_error'] == pytest.approx(ran['heading_error'], abs=1e-9)
    assert (tmp_path / 'report' / 'case_study.png').stat().st_size > 0
    rows = (tmp_path / 'report' / 'trajectories.csv').read_text().splitlines()
    assert rows[1].startswith('0,robot_1,0.78,-0.56,')
    # at t = 0, Upsilon and phi_term at each pose, as the controllers computed them
    ran = (case_study / 'run' / 'trajectories.csv').read_text().splitlines()
    columns = [(r.split(',')[1], r.split(',')[7], r.split(',')[10]) for r in rows[1:7]]
    assert columns == [(r.split(',')[1], r.split(',')[7], r.split(',')[10]) for r in ran[1:7]]


def test_bad_bags_are_named(case_study, tmp_path, capsys):
    assert main(['report', '--bag', str(tmp_path / 'nothing')]) == 2
    assert 'no such bag folder' in capsys.readouterr().err
    (tmp_path / 'empty').mkdir()
    assert main(['report', '--bag', str(tmp_path / 'empty')]) == 2
    assert 'not a rosbag2 bag (no metadata.yaml)' in capsys.readouterr().err
    copy_topics(case_study / 'bag', tmp_path / 'clock_only', lambda t: t == '/clock')
    assert main(['report', '--bag', str(tmp_path / 'clock_only')]) == 2
    err = capsys.readouterr().err
    assert 'no odometry of /robot_1/odom' in err and '/clock' in err
    assert main(['case-study', '--bag', str(case_study / 'bag'), '--no-plot', '--out',
                 str(tmp_path / 'again')]) == 2
    assert 'exists already' in capsys.readouterr().err


def test_bag_messages_read_back_as_the_messages_the_run_published(tmp_path):
    published = []

    class Spy:
        def subscriptions(self):
            return {t: (lambda m, now, t=t: published.append((t, now, m)) or [])
                    for t in writer.subscriptions()}

        def timers(self):
            return []

    writer = BagWriter(tmp_path / 'bag', CONFIG)
    run_fleet(CONFIG, 2.0, listeners=[writer, Spy()])
    writer.close()
    _, messages = read_bag(tmp_path / 'bag')
    recorded = list(messages)
    assert len(recorded) == len(published)
    by_topic = {}
    for topic, now, msg in published:
        by_topic.setdefault(topic, []).append((now, msg))
    for item in recorded:
        now, msg = by_topic[item.topic].pop(0)
        assert item.stamp == pytest.approx(now, abs=1e-9)
        if item.topic.endswith('/odom'):
            assert (item.message.x, item.message.y) == (msg.x, msg.y)
            assert item.message.phi == pytest.approx(msg.phi, abs=1e-12)
        elif item.topic.endswith('/fcbf_status'):
            assert item.message == msg.__class__(**{**msg.__dict__, 'stamp': item.stamp})
        elif item.topic == '/fleet/markers':
            assert [m.ns for m in item.message.markers] == [m.ns for m in msg.markers]


@pytest.mark.slow
def test_rclpy_deserialises_every_message_of_the_bag_to_the_same_content(case_study):
    require_rclpy()
    from rclpy.serialization import deserialize_message  # noqa: PLC0415
    seen = set()
    with rosbag2.Reader(case_study / 'bag') as reader:
        for connection, timestamp, data in reader.messages():
            package, _, name = connection.msgtype.split('/')
            cls = getattr(importlib.import_module(f'{package}.msg'), name)
            ours = STORE.deserialize_cdr(data, connection.msgtype)
            theirs = deserialize_message(bytes(data), cls)
            stamp = timestamp * 1e-9
            assert decode(connection.topic, theirs, stamp) == \
                decode(connection.topic, ours, stamp), connection.topic
            seen.add(connection.msgtype)
    assert seen == {'nav_msgs/msg/Odometry', 'geometry_msgs/msg/Twist',
                    'diagnostic_msgs/msg/DiagnosticStatus', 'rcl_interfaces/msg/ParameterEvent',
                    'rosgraph_msgs/msg/Clock', 'visualization_msgs/msg/MarkerArray',
                    'geometry_msgs/msg/PoseArray'}


def test_the_bag_records_what_the_nodes_declare_they_publish():
    admission = load_fleet_config(default_params_file('admission.yaml'))
    for config in (CONFIG, admission):
        declared = {t for logic in (SimulatorLogic(config.simulator), SupervisorLogic(
            config.supervisor), *(ControllerLogic(p) for p in config.controllers.values()))
            for t in logic.publications()}
        assert set(bag_topics(config)) == declared
    assert '/robot_1/admission' in bag_topics(admission)
    assert '/robot_1/admission' not in bag_topics(CONFIG)


@pytest.mark.slow
def test_a_coordinated_entry_bag_holds_its_admissions(tmp_path):
    config = load_fleet_config(default_params_file('admission.yaml'))
    writer = BagWriter(tmp_path / 'bag', config)
    run_fleet(config, 8.0, listeners=[writer])
    writer.close()
    with rosbag2.Reader(tmp_path / 'bag') as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert len(counts) == 29 + len(config.robots)
    for robot in config.robots:
        assert counts[f'/{robot}/admission'] > 0
    _, messages = read_bag(tmp_path / 'bag')
    admissions = [m for m in messages if m.topic.endswith('/admission')]
    assert all(isinstance(m.message, Admission) and f'/{m.message.robot}/admission' == m.topic
               for m in admissions)
    assert any(m.message.admitted for m in admissions)
    assert not all(m.message.admitted for m in admissions)


@pytest.mark.slow
def test_a_fleet_over_dds_records_a_bag_with_its_own_metrics(tmp_path):
    require('cyclonedds')
    out = tmp_path / 'fleet'
    assert main(['fleet', '--transport', 'dds', '--loopback', '--out', str(out), '--bag',
                 str(tmp_path / 'bag'), '--no-plot']) == 0, \
        (out / 'logs' / 'unicycle_sim.log').read_text()
    assert main(['report', '--bag', str(tmp_path / 'bag'), '--out', str(tmp_path / 'report'),
                 '--no-plot']) == 0
    run = json.loads((out / 'metrics.json').read_text())
    report = json.loads((tmp_path / 'report' / 'metrics.json').read_text())
    del run['fleet']['wall_time']
    report.pop('missing')
    assert _close(report, run)
    with rosbag2.Reader(tmp_path / 'bag') as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert all(counts[t] > 0 for t in ('/clock', '/fleet/markers', '/fleet/status',
                                       '/robot_6/odom', '/robot_6/cmd_vel'))
