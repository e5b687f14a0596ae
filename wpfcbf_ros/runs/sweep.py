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
Parameter sweeps: the same campaign layouts under every setting of some controller parameters.

``--sweep name=v1,v2,...`` names a controller parameter and its values, each parsed by
the parameter's type and checked by the schema; several sweeps make a grid
(:func:`itertools.product`, the first parameter varying slowest). Every setting runs the same
layouts (layout ``k`` of the seed), so settings differ only by the parameters.
"""

import itertools
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.runs.campaign import LayoutResult, LayoutTask, run_layout_task, summarise, \
    with_resolution
from wpfcbf_ros.runs.config import FleetConfig
from wpfcbf_ros.runs.executors import run_tasks
from wpfcbf_ros.params.schema import CONTROLLER
from wpfcbf_ros.params.validate import check_value, validate_parameters

__all__ = ['apply_setting', 'parse_sweep', 'run_sweep', 'sweep_settings']

#: Parameter types a sweep value can be written in, and how the text is read.
_READERS: Dict[str, Callable[[str], Any]] = {
    'double': float, 'integer': int, 'string': str,
    'bool': lambda text: {'true': True, 'false': False}[text.lower()],
}
#: Controller parameters a fleet sets per robot, which a sweep cannot set.
_PER_ROBOT = ('robot_name', 'neighbours', 'fleet_order')


def _read(name: str, text: str) -> Any:
    spec = CONTROLLER[name]
    try:
        value = _READERS[spec.type](text.strip())
    except (KeyError, ValueError):
        raise ParameterError(name, f'expected a {spec.type} value, got {text!r}') from None
    return check_value(spec, value)


def parse_sweep(text: str) -> Tuple[str, List[Any]]:
    """
    Return the name and the values of one ``name=v1,v2,...``.

    Raises
    ------
    ParameterError
        The text has no ``=`` or no value, the name is not a controller parameter that can be
        swept, or a value is not of the parameter's type or breaks its rule.

    """
    name, sep, values = text.partition('=')
    name = name.strip()
    if not sep or not values.strip():
        raise ParameterError('--sweep', f'expected name=v1,v2,..., got {text!r}')
    if name not in CONTROLLER:
        raise ParameterError(name, 'unknown controller parameter')
    if name in _PER_ROBOT:
        raise ParameterError(name, 'cannot be swept: the fleet sets it per robot')
    if CONTROLLER[name].type not in _READERS:
        raise ParameterError(name, f'cannot be swept: a {CONTROLLER[name].type} parameter')
    return name, [_read(name, v) for v in values.split(',')]


def sweep_settings(axes: Sequence[Tuple[str, Sequence[Any]]]) -> List[Dict[str, Any]]:
    """Return every setting of the grid of ``axes``, the first axis varying slowest."""
    names = [name for name, _ in axes]
    if len(set(names)) != len(names):
        raise ParameterError('--sweep', f'a parameter is swept twice: {names}')
    return [dict(zip(names, values, strict=True))
            for values in itertools.product(*(v for _, v in axes))]


def apply_setting(config: FleetConfig, setting: Mapping[str, Any]) -> FleetConfig:
    """
    Return ``config`` with ``setting`` in every controller, validated as a whole.

    The supervisor's copies of the same names (the barrier, ``deadlock.delta``) follow, so that
    its stage weights and heading bounds are those of the controllers.
    """
    controllers = {name: validate_parameters(CONTROLLER, {**p, **setting})
                   for name, p in config.controllers.items()}
    supervisor = dict(config.supervisor)
    supervisor.update({k: v for k, v in setting.items() if k in supervisor})
    return FleetConfig(config.source, config.simulator, supervisor, controllers)


def run_sweep(config: FleetConfig, axes: Sequence[Tuple[str, Sequence[Any]]], robots: int,
              layouts: int, seed: int, duration: float, resolution: bool,
              progress: Callable[[int, int, LayoutResult], None] = lambda k, n, r: None,
              jobs: int = 1, scheduler: Optional[str] = None) -> Dict[str, Any]:
    """
    Run the campaign's layouts under every setting; one row per setting (``sweep.json``).

    All settings' layouts go to the workers together. Each row holds the setting, then the
    fields of :func:`~wpfcbf_ros.runs.campaign.summarise`.
    """
    settings = sweep_settings(axes)
    configs = [apply_setting(with_resolution(config, resolution), s) for s in settings]
    tasks = [LayoutTask(c, robots, seed, k, duration) for c in configs for k in range(layouts)]
    start = time.perf_counter()
    finished = []

    def done(k: int, result: LayoutResult) -> None:
        finished.append(k)
        progress(len(finished), len(tasks), result)
    results = run_tasks(run_layout_task, tasks, jobs, scheduler, done)
    rows = [{**s, **summarise(results[i * layouts:(i + 1) * layouts])}
            for i, s in enumerate(settings)]
    return {'robots': robots, 'layouts': layouts, 'seed': seed, 'duration': duration,
            'resolution': 'on' if resolution else 'off',
            'parameters': [name for name, _ in axes], 'rows': rows,
            'wall_time': time.perf_counter() - start}
