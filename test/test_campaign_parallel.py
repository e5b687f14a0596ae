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

"""Campaigns in worker processes, on a Dask cluster and as sweeps give the same layouts."""

import importlib
import json
import os
import threading
import time
import warnings

import numpy as np
import pytest

from ament_support import skip_or_fail
from wpfcbf_ros.optional import MissingDependencyError
from wpfcbf_ros.cli.main import main as wpfcbf
from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.runs import executors
from wpfcbf_ros.runs.campaign import DETAIL_FIELDS, run_campaign
from wpfcbf_ros.runs.config import load_fleet_config
from wpfcbf_ros.runs.sweep import parse_sweep, run_sweep, sweep_settings

SMALL = {'robots': 3, 'layouts': 3, 'seed': 11, 'duration': 25.0, 'resolution': True}


def without_wall_time(result):
    return {k: v for k, v in result.items() if k != 'wall_time'}


@pytest.fixture(scope='module')
def config():
    return load_fleet_config()


@pytest.fixture(scope='module')
def serial(config):
    return run_campaign(config, **SMALL, jobs=1)


@pytest.mark.slow
def test_layouts_detail_lists_every_layout_in_order(serial):
    detail = serial['layouts_detail']
    assert [d['index'] for d in detail] == [0, 1, 2]
    assert all(set(d) == {'index', *DETAIL_FIELDS} for d in detail)
    assert serial['all_converged_rate'] == sum(d['all_converged'] for d in detail) / 3
    assert json.loads(json.dumps(serial)) == serial


def test_robots_in_g_and_the_heading_over_the_whole_time_in_g_are_reported(serial):
    detail = serial['layouts_detail']
    assert any(d['robots_in_g'] > 0 for d in detail)
    for d in detail:
        assert 0 <= d['robots_in_g'] <= SMALL['robots']
        assert d['all_converged'] == (d['robots_in_g'] == SMALL['robots'])
        # the whole time in G includes the end, and Prop. 2 bounds every step in G
        assert d['worst_heading_ratio'] - 1e-12 <= d['worst_heading_ratio_in_g'] <= 1.0
    counts = [d['robots_in_g'] for d in detail]
    assert serial['robots_in_g'] == {'min': min(counts), 'median': float(np.median(counts)),
                                     'max': max(counts)}
    assert serial['worst_heading_ratio_in_g'] == max(d['worst_heading_ratio_in_g']
                                                     for d in detail)


@pytest.mark.slow
def test_two_jobs_give_the_same_campaign_as_one(config, serial):
    parallel = run_campaign(config, **SMALL, jobs=2)
    assert without_wall_time(parallel) == without_wall_time(serial)


def _parent(_task):
    return os.getppid()


def test_workers_start_from_a_fork_server_not_from_a_fork_of_this_process():
    """Forking this process while another thread holds a lock could deadlock the child."""
    worker = threading.Thread(target=time.sleep, args=(1.0,))   # a thread, as tqdm's
    worker.start()
    with warnings.catch_warnings():
        warnings.simplefilter('error', DeprecationWarning)   # Python 3.12: fork with threads
        parents = executors.run_tasks(_parent, [0, 1, 2], jobs=2)
    worker.join()
    assert os.getpid() not in parents


@pytest.mark.slow
def test_a_dask_cluster_on_loopback_gives_the_same_campaign(config, serial):
    try:
        import distributed  # noqa: PLC0415 (an optional dependency)
    except ImportError as exc:
        skip_or_fail(f'Dask distributed is not installed ({exc}): pip install ".[cluster]"',
                     'WPFCBF_REQUIRE_DASK')
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host='127.0.0.1', dashboard_address=None)
    try:
        with distributed.Client(cluster) as client:
            workers = client.scheduler_info()['workers']
            addresses = [cluster.scheduler_address, *workers,
                         *(w['nanny'] for w in workers.values())]
        assert all(a.startswith('tcp://127.0.0.1:') for a in addresses), addresses
        done = []
        result = run_campaign(config, **SMALL, scheduler=cluster.scheduler_address,
                              progress=lambda k, n, r: done.append(k))
    finally:
        cluster.close()
    assert without_wall_time(result) == without_wall_time(serial)
    assert sorted(done) == [1, 2, 3]


def test_a_missing_dask_says_how_to_install_it(monkeypatch, capsys):
    real = importlib.import_module

    def no_dask(name, *args):
        if name == 'distributed':
            raise ModuleNotFoundError("No module named 'distributed'", name='distributed')
        return real(name, *args)
    monkeypatch.setattr(importlib, 'import_module', no_dask)
    with pytest.raises(MissingDependencyError, match=r"wpfcbf_ros\[cluster\]"):
        executors.run_tasks(abs, [1], scheduler='tcp://127.0.0.1:1')
    assert wpfcbf(['campaign', '--robots', '2', '--layouts', '1', '--scheduler',
                   'tcp://127.0.0.1:1']) == 2
    assert "pip install 'wpfcbf_ros[cluster]'" in capsys.readouterr().err


@pytest.mark.slow
def test_a_sweep_runs_the_same_layouts_under_each_setting(config, serial, tmp_path):
    small = {**SMALL, 'layouts': 2}
    result = run_sweep(config, [parse_sweep('fcbf.gamma=1.0,3'),
                                parse_sweep('deadlock.resolution=true')], **small, jobs=2)
    assert [(r['fcbf.gamma'], r['deadlock.resolution']) for r in result['rows']] == [
        (1.0, True), (3.0, True)]
    assert result['rows'][0]['layouts_detail'] == serial['layouts_detail'][:2]
    assert result['rows'][1]['layouts_detail'] != result['rows'][0]['layouts_detail']


@pytest.mark.slow
def test_the_sweep_command_writes_json_csv_and_plot(tmp_path):
    code = wpfcbf(['campaign', '--robots', '2', '--layouts', '2', '--duration', '3', '--jobs',
                   '1', '--sweep', 'fcbf.gamma=0.5,1.0', '--sweep', 'fcbf.rho=0.25,0.5',
                   '--out', str(tmp_path)])
    rows = json.loads((tmp_path / 'sweep.json').read_text())['rows']
    # exit code 1 unless every layout of every setting arrived safely
    assert code == (0 if all(r['all_converged_rate'] == 1.0 and r['collisions'] == 0 and
                             r['wall_violations'] == 0 for r in rows) else 1)
    assert [(r['fcbf.gamma'], r['fcbf.rho']) for r in rows] == [
        (0.5, 0.25), (0.5, 0.5), (1.0, 0.25), (1.0, 0.5)]
    assert len((tmp_path / 'sweep.csv').read_text().splitlines()) == 5
    assert (tmp_path / 'sweep.png').read_bytes()[:4] == b'\x89PNG'


@pytest.mark.parametrize(('text', 'match'), [
    ('foo=1', 'foo: unknown controller parameter'),
    ('fcbf.gamma=abc', "fcbf.gamma: expected a double value, got 'abc'"),
    ('fcbf.gamma=-1', 'fcbf.gamma: expected > 0'),
    ('barrier.p=2.5', 'barrier.p: expected a integer value'),
    ('fcbf.gamma', 'expected name=v1,v2'),
    ('robot_name=a', 'cannot be swept'),
    ('arena.bounds=1', 'cannot be swept'),
])
def test_bad_sweeps_name_what_is_wrong(text, match):
    with pytest.raises(ParameterError, match=match):
        parse_sweep(text)


def test_a_parameter_swept_twice_is_an_error():
    with pytest.raises(ParameterError, match='swept twice'):
        sweep_settings([parse_sweep('fcbf.gamma=1.0'), parse_sweep('fcbf.gamma=2.0')])


@pytest.mark.parametrize(('argv', 'match'), [
    (['--jobs', '0'], 'argument --jobs: expected an integer of at least 1, got 0'),
    (['--sweep', 'foo=1'], 'foo: unknown controller parameter'),
    (['--sweep', 'fcbf.gamma=abc'], 'fcbf.gamma: expected a double value'),
])
def test_campaign_cli_rejects_bad_options(argv, match, capsys):
    assert wpfcbf(['campaign', '--robots', '2', '--layouts', '1', *argv]) == 2
    assert match in capsys.readouterr().err
