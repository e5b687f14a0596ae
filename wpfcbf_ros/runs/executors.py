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
Run independent tasks in worker processes or on a Dask cluster, results in task order.

Local runs use the standard library's :class:`concurrent.futures.ProcessPoolExecutor`, its
workers forked from a fork server (:func:`_worker_context`); runs beyond one machine use a
running Dask ``distributed`` scheduler (the ``cluster`` extra), whose workers must be able to
import :mod:`wpfcbf_ros`. Either way the results come back in the order of the tasks, so they
do not depend on where or how many at a time the tasks ran.
"""

from concurrent.futures import as_completed, ProcessPoolExecutor
import multiprocessing
from multiprocessing.context import BaseContext
from typing import Any, Callable, List, Optional, Sequence

from wpfcbf_ros.optional import import_optional
from wpfcbf_ros.errors import ParameterError

__all__ = ['CONNECT_TIMEOUT', 'run_tasks']

#: Seconds to wait for a Dask scheduler to answer.
CONNECT_TIMEOUT = 10.0


def _local(fn: Callable[[Any], Any], tasks: Sequence[Any], jobs: int,
           done: Callable[[int, Any], None]) -> List[Any]:
    results: List[Any] = [None] * len(tasks)
    if jobs == 1:
        for k, task in enumerate(tasks):
            results[k] = fn(task)
            done(k, results[k])
        return results
    with ProcessPoolExecutor(max_workers=max(1, min(jobs, len(tasks))),
                             mp_context=_worker_context(fn)) as pool:
        futures = {pool.submit(fn, task): k for k, task in enumerate(tasks)}
        for future in as_completed(futures):
            k = futures[future]
            results[k] = future.result()
            done(k, results[k])
    return results


def _worker_context(fn: Callable[[Any], Any]) -> Optional[BaseContext]:
    """
    Return how the worker processes start: from a fork server where the platform has one.

    A fork of this process could deadlock in the child, where another thread (a progress bar's,
    the middleware's) held a lock at the fork; the fork server is a process of one thread,
    which imports ``fn``'s module once and forks each worker from there. Elsewhere (Windows)
    the platform's default, which spawns.
    """
    if 'forkserver' not in multiprocessing.get_all_start_methods():
        return None
    context = multiprocessing.get_context('forkserver')
    context.set_forkserver_preload([fn.__module__])
    return context


def _dask(fn: Callable[[Any], Any], tasks: Sequence[Any], address: str,
          done: Callable[[int, Any], None]) -> List[Any]:
    distributed = import_optional(
        'distributed', ('distributed', 'dask'),
        "--scheduler needs Dask distributed: python3 -m pip install 'wpfcbf_ros[cluster]' "
        "(or pip install 'dask[distributed]')")
    try:
        client = distributed.Client(address, timeout=CONNECT_TIMEOUT)
    except OSError as exc:
        raise ParameterError('--scheduler', f'no Dask scheduler answers at {address}: '
                                            f'{exc}') from None
    with client:
        futures = client.map(fn, list(tasks), pure=False)
        index = {future.key: k for k, future in enumerate(futures)}
        for future in distributed.as_completed(futures):
            done(index[future.key], future.result())
        return client.gather(futures)


def run_tasks(fn: Callable[[Any], Any], tasks: Sequence[Any], jobs: int = 1,
              scheduler: Optional[str] = None,
              done: Callable[[int, Any], None] = lambda k, result: None) -> List[Any]:
    """
    Return ``[fn(task) for task in tasks]``, computed in parallel.

    Parameters
    ----------
    fn : callable
        A module-level function (it is pickled by reference).
    tasks : sequence
        Its arguments, one per task; picklable.
    jobs : int
        Worker processes on this machine (1: in this process). Ignored with ``scheduler``.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://HOST:PORT``): the tasks run on its workers.
    done : callable
        Called as ``done(k, result)`` as each task finishes, in completion order.

    Raises
    ------
    ParameterError
        ``jobs`` is below 1, or no Dask scheduler answers at ``scheduler``.
    MissingDependencyError
        ``scheduler`` is given and Dask distributed is not installed.

    """
    if scheduler is not None:
        return _dask(fn, tasks, scheduler, done)
    if jobs < 1:
        raise ParameterError('--jobs', f'expected at least 1, got {jobs}')
    return _local(fn, tasks, jobs, done)
