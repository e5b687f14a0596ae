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
Campaigns: many random layouts run headless, to measure how often a whole fleet arrives.

Layouts follow the deadlock issue: the virtual point of every robot with Omega between 1.4 and 4,
for the case study's |kappa| = 1.22 (for another kappa the band scales with |kappa|, so that
Omega / |kappa| keeps the same range for G and for every similar, larger G), at least 0.3 m from
the polar centre and 0.15 m inside the walls, robots at least 0.3 m apart,
random headings; layout ``k`` of seed ``s`` is drawn from ``numpy.random.default_rng([s, k])``.
Each layout runs the fleet-scale controller, the simulator and Algorithm 1 with a control step
at every simulator step. The fleet *arrives* when every robot is in G at the same instant
(Upsilon >= 0 under its current weights), stronger than Algorithm 1's per-robot, sticky
``converged``: a robot pushed out of G by a neighbour after converging does not count. Heading
errors are measured against their bounds at that instant.
"""

from dataclasses import dataclass
import math
import time
from typing import Any, Callable, Dict, List, Optional, Sequence

import numpy as np

from wpfcbf_ros.constants import StallState
from wpfcbf_ros.control.controller import barrier_from_parameters
from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.fleet.admission import planner_from_parameters, virtual_points
from wpfcbf_ros.fleet.algorithm1 import Algorithm1, resolve_mu_safe
from wpfcbf_ros.fleet.batch import FleetController
from wpfcbf_ros.runs.config import FleetConfig
from wpfcbf_ros.runs.executors import run_tasks
from wpfcbf_ros.runs.in_g import InGRecord
from wpfcbf_ros.fleet.simulator import UnicycleFleet
from wpfcbf_ros.params.schema import SIMULATOR
from wpfcbf_ros.params.validate import validate_parameters
from wpfcbf_ros.params.views import ControllerParameters, SupervisorParameters

__all__ = ['DETAIL_FIELDS', 'LayoutResult', 'LayoutTask', 'random_layout', 'run_campaign',
           'run_layout', 'run_layout_task', 'summarise', 'with_resolution']

OMEGA_RANGE = (1.4, 4.0)
#: The |kappa| that OMEGA_RANGE is written for; the band is scaled by |kappa| / LAYOUT_KAPPA.
LAYOUT_KAPPA = 1.22
MIN_SEPARATION = 0.3
CENTRE_CLEARANCE = 0.3
WALL_CLEARANCE = 0.15
#: Attempts :func:`random_layout` draws and screens at once.
LAYOUT_BATCH = 4096


def random_layout(rng: np.random.Generator, robots: int, controller: ControllerParameters,
                  attempts: int = 200000) -> np.ndarray:
    """
    Draw initial poses (N, 3) by rejection sampling; raise if the constraints cannot be met.

    ``controller`` gives G (``barrier.*``), ``nid.l`` and the arena (``arena.bounds``). Each
    attempt draws x, y and the heading, uniformly and in that order, and keeps the pose if its
    virtual point is :data:`CENTRE_CLEARANCE` from the polar centre and in the Omega band
    (:data:`OMEGA_RANGE`), and it is :data:`MIN_SEPARATION` from every pose kept so far. The
    attempts are drawn :data:`LAYOUT_BATCH` at a time and screened together, so that a fleet
    that does not fit fails in a second; the poses, and where ``rng`` is left, are those of
    drawing the attempts one at a time.
    """
    barrier = barrier_from_parameters(controller.barrier)
    l = controller.nid.l  # noqa: E741
    xmin, xmax, ymin, ymax = controller.arena.bounds
    centre = np.array(barrier.polar_centre)
    band = barrier.abs_kappa / LAYOUT_KAPPA
    lowest, highest = OMEGA_RANGE[0] * band, OMEGA_RANGE[1] * band
    low = np.array([xmin + WALL_CLEARANCE, ymin + WALL_CLEARANCE, -math.pi])
    high = np.array([xmax - WALL_CLEARANCE, ymax - WALL_CLEARANCE, math.pi])
    margin = 1e-9 * (1.0 + highest)     # the batch screen's room for rounding

    def admissible(pose: np.ndarray) -> bool:
        r = pose[:2] + l * np.array([math.cos(pose[2]), math.sin(pose[2])])
        return bool(np.hypot(*(r - centre)) >= CENTRE_CLEARANCE and
                    lowest <= float(barrier.omega(r[0], r[1])) <= highest)

    poses: List[np.ndarray] = []
    drawn = 0
    while drawn < attempts:
        state = rng.bit_generator.state
        batch = rng.uniform(low, high, size=(min(LAYOUT_BATCH, attempts - drawn), 3))
        r = batch[:, :2] + l * np.stack((np.cos(batch[:, 2]), np.sin(batch[:, 2])), axis=-1)
        # a screen with room for rounding: every pose admissible() keeps passes it
        omega = barrier.omega(r[:, 0], r[:, 1])
        screened = np.flatnonzero((np.hypot(*(r - centre).T) >= CENTRE_CLEARANCE - 1e-9)
                                  & (omega >= lowest - margin) & (omega <= highest + margin))
        if poses:                   # too close to a pose kept already: never kept
            kept = np.array(poses)[:, :2]
            gaps = np.hypot(batch[screened, None, 0] - kept[:, 0],
                            batch[screened, None, 1] - kept[:, 1]).min(axis=1)
            screened = screened[gaps >= MIN_SEPARATION - 1e-9]
        for k in screened:
            pose = batch[k]
            if admissible(pose) and \
                    all(np.hypot(*(pose[:2] - q[:2])) >= MIN_SEPARATION for q in poses):
                poses.append(pose)
                if len(poses) == robots:
                    rng.bit_generator.state = state    # and on past this batch's k + 1 attempts
                    rng.uniform(low, high, size=(k + 1, 3))
                    return np.array(poses)
        drawn += len(batch)
    raise ParameterError('robots', f'could not place {robots} robots under the layout rules')


@dataclass(frozen=True)
class LayoutResult:
    """Outcome of one layout."""

    all_converged: bool
    converge_time: Optional[float]
    collisions: int
    wall_violations: int
    worst_heading_ratio: float
    sim_time: float
    stalls: int
    detours: int
    robots_in_g: int
    worst_heading_ratio_in_g: float


def run_layout(poses: np.ndarray, config: FleetConfig, duration: float) -> LayoutResult:
    """Run one layout to convergence or ``duration``."""
    names = [f'robot_{i + 1}' for i in range(len(poses))]
    sim_params = {k: v for k, v in config.simulator.items() if k in SIMULATOR}
    sim_params.update(robots=names, initial_poses=poses.ravel().tolist())
    sim = UnicycleFleet(validate_parameters(SIMULATOR, sim_params))
    controller_params = dict(next(iter(config.controllers.values())))
    controller_params.update(robot_name='', neighbours=())
    ctl = FleetController(controller_params)
    sup = SupervisorParameters.from_values(config.supervisor)
    algorithm = Algorithm1(names, sup.mu_large, resolve_mu_safe(sup), sup.deadlock.delta)
    weights = np.array([algorithm.weights('nominal')] * len(names))
    record = InGRecord(len(names), sup.barrier.sigma3, sup.barrier.p)
    collisions = walls = stalls = detours = 0
    arrived = False
    admission = planner_from_parameters(sup)
    l = ctl.view.nid.l  # noqa: E741
    if admission is not None:
        admission.start(virtual_points(sim.poses, l), sim.time)
    upsilon = np.full(len(names), -np.inf)
    while True:
        hold = None
        if admission is not None:
            admission.update(virtual_points(sim.poses, l),
                             sim.poses[:, 2], upsilon >= 0.0, sim.time)
            hold = admission.hold_targets()
        result = ctl.compute(sim.poses, weights[:, 0], weights[:, 1], hold)
        upsilon = result.upsilon
        record.update(result.upsilon, sim.poses[:, 2], result.phi_term, weights[:, 1])
        stalls += int(np.count_nonzero(result.deadlock == StallState.STALLED))
        detours += int(np.count_nonzero(result.deadlock == StallState.DETOUR))
        for i, name in enumerate(names):
            if hold is not None and hold[0][i]:
                continue            # held: not in Algorithm 1 until admitted
            switch = algorithm.report(name, algorithm.stage(name), float(result.upsilon[i]),
                                      float(result.lie_norm[i]), sim.time)
            if switch is not None:
                weights[i] = switch.mu1, switch.mu2
        arrived = bool(np.all(result.upsilon >= 0.0))
        if arrived or sim.time >= duration - 1e-9:
            break
        sim.set_commands(result.v, result.omega, sim.time)
        report = sim.step()
        collisions += len(report.collisions)
        walls += len(report.wall_violations)
    inside = result.upsilon >= 0.0
    ratios = record.ratios(sim.poses[:, 2], result.phi_term, weights[:, 1])
    ratio = float(np.max(ratios[inside], initial=0.0))
    return LayoutResult(arrived, sim.time if arrived else None, collisions, walls, ratio,
                        sim.time, stalls, detours, record.robots_in_g, record.worst_ratio)


#: The per-layout fields of ``campaign.json`` (``layouts_detail``), besides ``index``.
DETAIL_FIELDS = ('all_converged', 'converge_time', 'collisions', 'wall_violations',
                 'worst_heading_ratio', 'sim_time', 'robots_in_g', 'worst_heading_ratio_in_g')


def with_resolution(config: FleetConfig, resolution: bool) -> FleetConfig:
    """Return ``config`` with ``deadlock.resolution`` set in every controller."""
    controllers = {name: dict(p, **{'deadlock.resolution': resolution})
                   for name, p in config.controllers.items()}
    return FleetConfig(config.source, config.simulator, config.supervisor, controllers)


@dataclass(frozen=True)
class LayoutTask:
    """One layout to run: layout ``index`` of ``seed`` under ``config``."""

    config: FleetConfig
    robots: int
    seed: int
    index: int
    duration: float


def run_layout_task(task: LayoutTask) -> LayoutResult:
    """Draw the task's layout and run it (a module-level function, for worker processes)."""
    base = ControllerParameters.from_values(next(iter(task.config.controllers.values())))
    poses = random_layout(np.random.default_rng([task.seed, task.index]), task.robots, base)
    return run_layout(poses, task.config, task.duration)


def _in_g_summary(counts: Sequence[int]) -> Dict[str, Optional[float]]:
    if not counts:
        return {'min': None, 'median': None, 'max': None}
    return {'min': int(min(counts)), 'median': float(np.median(counts)),
            'max': int(max(counts))}


def summarise(results: Sequence[LayoutResult]) -> Dict[str, Any]:
    """Return the fleet-level figures of layouts' results and each layout's, by index."""
    times = [r.converge_time for r in results
             if r.all_converged and r.converge_time is not None]
    summary: Dict[str, Optional[float]] = {'median': None, 'p95': None, 'max': None}
    if times:
        summary = {'median': float(np.median(times)), 'p95': float(np.percentile(times, 95)),
                   'max': float(max(times))}
    return {
        'all_converged_rate': sum(r.all_converged for r in results) / max(1, len(results)),
        'collisions': sum(r.collisions for r in results),
        'wall_violations': sum(r.wall_violations for r in results),
        'worst_heading_ratio': max((r.worst_heading_ratio for r in results), default=0.0),
        'worst_heading_ratio_in_g': max((r.worst_heading_ratio_in_g for r in results),
                                        default=0.0),
        'robots_in_g': _in_g_summary([r.robots_in_g for r in results]),
        'converge_time': summary,
        'layouts_detail': [{'index': k, **{f: getattr(r, f) for f in DETAIL_FIELDS}}
                           for k, r in enumerate(results)],
    }


def run_campaign(config: FleetConfig, robots: int, layouts: int, seed: int, duration: float,
                 resolution: bool,
                 progress: Callable[[int, int, LayoutResult], None] = lambda k, n, r: None,
                 jobs: int = 1, scheduler: Optional[str] = None) -> Dict[str, Any]:
    """
    Run ``layouts`` random layouts and summarise them (the ``campaign.json`` fields).

    The layouts run in ``jobs`` worker processes, or on the Dask cluster at ``scheduler``
    (:func:`~wpfcbf_ros.runs.executors.run_tasks`); every figure but ``wall_time`` is the
    same whatever runs them. ``progress(done, total, result)`` is called as layouts finish.
    """
    config = with_resolution(config, resolution)
    tasks = [LayoutTask(config, robots, seed, k, duration) for k in range(layouts)]
    start = time.perf_counter()
    finished = []

    def done(k: int, result: LayoutResult) -> None:
        finished.append(k)
        progress(len(finished), layouts, result)
    results = run_tasks(run_layout_task, tasks, jobs, scheduler, done)
    return {
        'robots': robots, 'layouts': layouts, 'seed': seed, 'duration': duration,
        'resolution': 'on' if resolution else 'off', **summarise(results),
        'wall_time': time.perf_counter() - start,
    }
