"""Run a study's missing chunks as Dask tasks and write each part as it comes back.

With no scheduler a ``distributed.LocalCluster`` is started (``workers`` processes, one
thread each, numba limited to an even share of the cores, no dashboard) and closed at the
end; with ``scheduler`` the client connects to it (``dask scheduler`` / ``dask worker``,
README). Each task gets the study context and its chunk's factor values and returns the
chunk's Parquet bytes; the driver writes them atomically (store.py), so a worker lost
mid-task only costs that task's rerun (Dask reschedules it) and an interrupted study
resumes from the parts on disk.
"""

import dataclasses
import math
import os
import sys
import time

from enm2d_ros import __version__
from enm2d_ros.core.errors import InputDataError
from enm2d_ros.sweep.design import chunk_bounds, make_design
from enm2d_ros.sweep.runner import SweepContext, chunk_rows, run_chunk
from enm2d_ros.sweep.store import ResultStore

CONNECT_TIMEOUT_S = 30.0


@dataclasses.dataclass(frozen=True)
class SweepSummary:
    """What :func:`run_study` did.

    Attributes
    ----------
    n_runs, n_chunks : int
        Size of the study.
    computed_chunks : tuple of int
        Chunks computed by this call (the others were already on disk).
    computed_runs, failed_runs : int
        Runs computed by this call, and how many of those failed.
    missing_chunks : tuple of int
        Chunks still missing (a task that failed; rerun to retry).
    wall_s : float
    """

    n_runs: int
    n_chunks: int
    computed_chunks: tuple
    computed_runs: int
    failed_runs: int
    missing_chunks: tuple
    wall_s: float

    @property
    def runs_per_s(self):
        """Return the runs computed per second of wall time."""
        return self.computed_runs / self.wall_s if self.wall_s > 0 else math.nan


class Progress:
    """A progress line with runs per second, on a terminal redrawn in place."""

    def __init__(self, name, total_runs, done_runs, stream, min_interval_s=2.0):
        self.name = name
        self.total = total_runs
        self.done = done_runs
        self.new = 0
        self.failed = 0
        self.stream = stream
        self.tty = hasattr(stream, 'isatty') and stream.isatty()
        self.start = time.monotonic()
        self.min_interval_s = 0.0 if self.tty else min_interval_s
        self._last = -math.inf

    def line(self):
        """Return the current progress text."""
        elapsed = time.monotonic() - self.start
        rate = self.new / elapsed if elapsed > 0 else 0.0
        left = self.total - self.done
        eta = f'{left / rate:.0f} s' if rate > 0 else '-'
        return (f'sweep {self.name}: {self.done}/{self.total} runs '
                f'({100.0 * self.done / max(self.total, 1):.0f}%), {rate:.3g} runs/s, '
                f'{self.failed} failed, ETA {eta}')

    def update(self, runs, failed, final=False):
        """Count a finished chunk and print the line when due."""
        self.done += runs
        self.new += runs
        self.failed += failed
        now = time.monotonic()
        if final or now - self._last >= self.min_interval_s:
            self._last = now
            end = '\n' if final or not self.tty else ''
            self.stream.write(('\r' if self.tty else '') + self.line() + end)
            self.stream.flush()


def local_cluster(workers=None):
    """Start a LocalCluster on 127.0.0.1: ``workers`` processes, one thread each.

    ``workers`` defaults to the cores; numba gets ``cores // workers`` threads in each.
    """
    import dask
    from distributed import LocalCluster

    cores = os.cpu_count() or 1
    workers = cores if workers is None else int(workers)
    if workers < 1:
        raise InputDataError(f'--workers must be >= 1, got {workers}')
    numba_threads = {'NUMBA_NUM_THREADS': str(max(1, cores // workers))}
    # The variable reaches a worker after its numba import (a spawned worker re-imports the
    # driver's main module first): run_chunk applies it (runner.apply_numba_threads). Not
    # Dask's pre-spawn environment, which would set it in this process too, where numba
    # refuses a changed value at its next compilation.
    with dask.config.set(LOCAL_CLUSTER_CONFIG):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                            host='127.0.0.1', dashboard_address=None, env=numba_threads)


LOCAL_CLUSTER_CONFIG = {
    'distributed.worker.profile.enabled': False,
    'distributed.admin.tick.interval': '500ms',
    'distributed.admin.system-monitor.interval': '2s',
    'distributed.worker.memory.monitor-interval': '1s',
}
"""Dask settings of the LocalCluster (its scheduler, nannies and workers), against Dask's
defaults of a 10 ms stack sample for the dashboard's profiler (there is no dashboard), an
event-loop health tick every 20 ms, system metrics every 500 ms and a memory check every
100 ms. Idle, a cluster of 2 workers took 8.8 % of a core with the defaults and 2.2 % with
these (the tick alone: 4.6 -> 2.0 % in the driver, 2.1 -> 1.0 % per worker); on 2 cores
that is time taken from the workers. A blocked event loop is still reported (after 3 s),
and a worker past its memory limit is still stopped by its nanny, within 1 s."""


def connect(scheduler):
    """Return a Client of the scheduler at ``scheduler``; InputDataError when unreachable."""
    from distributed import Client

    try:
        return Client(scheduler, timeout=CONNECT_TIMEOUT_S)
    except (OSError, TimeoutError) as error:
        raise InputDataError(f'cannot reach the Dask scheduler at {scheduler!r}: {error}') \
            from None


def _worker_version():
    import enm2d_ros

    return enm2d_ros.__version__


def check_workers(client):
    """Refuse workers whose enm2d_ros version differs from this one (or no worker).

    Returns the version of each worker ({address: version}).
    """
    versions = client.run(_worker_version)
    if not versions:
        raise InputDataError('the Dask cluster has no worker')
    wrong = {w: v for w, v in versions.items() if v != __version__}
    if wrong:
        raise InputDataError(f'Dask workers run another enm2d_ros version than {__version__}:'
                             f' {wrong}; install the same version on every worker')
    return versions


def run_study(study, out_dir, *, client=None, scheduler=None, workers=None,
              stream=sys.stderr, on_part=None):
    """Compute every chunk of ``study`` missing from ``out_dir``.

    Parameters
    ----------
    study : Study
    out_dir : str or Path
        Results folder (created; a resume must hold the same study).
    client : distributed.Client, optional
        Use this client (tests share one cluster); else ``scheduler`` or a LocalCluster.
    scheduler : str, optional
        Address of a running Dask scheduler, e.g. ``tcp://10.0.0.5:8786``.
    workers : int, optional
        Worker processes of the LocalCluster (default: the number of cores).
    stream : file
        Where the progress line goes.
    on_part : callable, optional
        Called as ``on_part(chunk, client)`` after each part is written.

    Returns
    -------
    SweepSummary
    """
    started = time.monotonic()
    design = make_design(study)
    store = ResultStore(out_dir)
    store.open(study, design)
    bounds = chunk_bounds(design.n_runs, study.chunk_size)
    done = store.done_chunks()
    todo = [c for c in range(len(bounds)) if c not in done]
    done_runs = sum(bounds[c][1] - bounds[c][0] for c in done if c < len(bounds))
    progress = Progress(study.name, design.n_runs, done_runs, stream)
    computed, missing, failed_runs = [], [], 0
    if todo:
        owned = []
        if client is None:
            if scheduler is None:
                # one run here first: the numba kernels are compiled (or loaded) into the
                # on-disk cache once, which the local workers then load, instead of each
                # worker compiling them at the same time on a cold cache
                chunk_rows(SweepContext.from_study(study), [0], design.rows(0, 1))
                owned.append(local_cluster(workers))
                from distributed import Client
                client = Client(owned[0])
            else:
                client = connect(scheduler)
            owned.insert(0, client)
        try:
            computed, missing, failed_runs = _compute(client, study, design, bounds, todo,
                                                      store, progress, on_part)
        finally:
            for thing in owned:
                thing.close()
    progress.update(0, 0, final=True)
    computed_runs = sum(bounds[c][1] - bounds[c][0] for c in computed)
    return SweepSummary(n_runs=design.n_runs, n_chunks=len(bounds),
                        computed_chunks=tuple(sorted(computed)), computed_runs=computed_runs,
                        failed_runs=failed_runs, missing_chunks=tuple(sorted(missing)),
                        wall_s=time.monotonic() - started)


TASKS_PER_WORKER_THREAD = 4
"""Chunks submitted ahead per worker thread: enough to keep every worker busy while the
driver writes parts, few enough that the driver, the scheduler and the workers hold a
bounded number of chunks whatever the study's size (a new chunk is submitted as one ends)."""


def _compute(client, study, design, bounds, todo, store, progress, on_part):
    from distributed import as_completed

    versions = check_workers(client)
    threads = sum(client.nthreads().values()) or len(versions)
    context = SweepContext.from_study(study)
    pending = iter(todo)
    futures = {}

    def submit_next():
        chunk = next(pending, None)
        if chunk is None:
            return None
        start, stop = bounds[chunk]
        future = client.submit(run_chunk, context, chunk, start, design.rows(start, stop),
                               pure=False, retries=1)
        futures[future] = chunk
        return future

    first = [f for f in (submit_next() for _ in range(TASKS_PER_WORKER_THREAD * threads))
             if f is not None]
    flow = as_completed(first)
    computed, missing, failed_runs = [], [], 0
    for future in flow:
        chunk = futures.pop(future)
        follower = submit_next()
        if follower is not None:
            flow.add(follower)
        try:
            data, failed = future.result()
        except Exception as error:  # noqa: BLE001 (a lost or crashed task: report, go on)
            missing.append(chunk)
            progress.stream.write(f'sweep {study.name}: chunk {chunk} not computed: '
                                  f'{type(error).__name__}: {error}\n')
            continue
        finally:
            future.release()
        store.write_part(chunk, data)
        failed_runs += failed
        computed.append(chunk)
        start, stop = bounds[chunk]
        progress.update(stop - start, failed)
        if on_part is not None:
            on_part(chunk, client)
    return computed, missing, failed_runs
