"""Benchmark of design sweeps: Dask throughput against raw simulate_many; study size.

1. Throughput, same design (the LAB stand-in LHS of config/studies/lab_lhs_uncertainty.yaml,
   ``--runs`` runs, 300 ms at 0.1 ms output), same machine, same run:
   * raw: one ``simulate_many`` call over the whole design in this process (numba threads =
     the cores), then (separately timed) ``evaluate_criteria`` per run, serially;
   * Dask: ``run_study`` on a LocalCluster of ``--workers`` processes (one thread, numba
     threads = cores / workers), warmed up (kernels loaded) before the clock starts; the
     time runs from the first task to the last Parquet part written.
   Target (issue 16): Dask end-to-end >= 0.9 x raw simulate_many. Raw and Dask runs are
   interleaved ``--repeats`` times (every other pair Dask first), after a small warm-up
   study: the ratio of each back-to-back pair, their median, and the best of each kind are
   printed (this machine's speed drifts by up to 1.5x within
   seconds, seen with one single-threaded simulate_many repeated: 14 to 23 ms per run).
2. Study size: LHS studies of ``--sizes`` runs with the same chunk size; wall time and the
   peak resident memory of the driver plus the workers (psutil, sampled every 0.2 s). The
   100k-run figure is extrapolated linearly from the largest size measured, and says so.

3. ``--active``: instead, active restraint against passive runs, in this process on one
   numba thread (what one worker does): ``runner.chunk_rows`` over the same runs of
   config/studies/active_restraint_seat.yaml (its base; 18 backsets, 200 ms at 0.1 ms
   output) with and without the study's ``active_restraint``, on the rigid ride and with
   the study's seat model; CPU per run and runs/s per core. The active runs are closed
   loops stepped sample by sample in Python (core.loop.simulate_closed_loop), the passive
   ones one simulate_many call per chunk.

4. ``--big-study [FILE]``: instead, the 100k-run LHS of
   config/studies/lab_lhs_restraint_100k.yaml (or FILE) run whole on the LocalCluster,
   after a ``--big-prefix-runs`` version of it: wall time, runs/s and the peak resident
   memory of the driver plus the workers, measured, not extrapolated.

Run: NUMBA_CACHE_DIR=build/numba_cache PYTHONPATH=. python bench/bench_sweep.py [--active]
"""

import argparse
import os
import statistics
import sys
import tempfile
import threading
import time

import numpy as np
import psutil
import yaml

from enm2d_ros.core.criteria import CriteriaInput, evaluate_criteria
from enm2d_ros.core.simulate import simulate_many
from enm2d_ros.sweep.cluster import local_cluster, run_study
from enm2d_ros.sweep.design import make_design
from enm2d_ros.sweep.factors import resolve_case
from enm2d_ros.sweep.runner import CRITERIA_CHANNELS, SweepContext, chunk_rows
from enm2d_ros.sweep.study import parse_study

HERE = os.path.dirname(os.path.abspath(__file__))
STUDY_FILE = os.path.join(HERE, '..', 'config', 'studies', 'lab_lhs_uncertainty.yaml')
TARGET_RATIO = 0.9
BIG_STUDY_RUNS = 100_000


def lab_study(runs, chunk_size):
    """Return the LAB LHS study with ``runs`` runs and ``chunk_size``."""
    with open(STUDY_FILE, encoding='utf-8') as stream:
        raw = yaml.safe_load(stream)
    raw['design']['runs'] = runs
    raw['chunk_size'] = chunk_size
    raw['name'] = f'{raw["name"]}-{runs}'
    return parse_study(raw, path=STUDY_FILE, text=yaml.safe_dump(raw))


def cpu_seconds():
    """Return the CPU time (user + system) of this process and its children (the workers)."""
    total = 0.0
    me = psutil.Process()
    for proc in [me] + me.children(recursive=True):
        try:
            times = proc.cpu_times()
        except psutil.Error:
            continue
        total += times.user + times.system
    return total


def raw_throughput(study):
    """Return (simulate_many runs/s, criteria runs/s, CPU s of simulate_many), in process."""
    design = make_design(study)
    cases = [resolve_case(study.base, {k: design.columns[k][i] for k in study.factor_keys})
             for i in range(design.n_runs)]
    motion = cases[0].motion(study.duration_s)
    models = [c.model for c in cases]
    simulate_many(models[:2], motion, study.duration_s, study.output_s, dt_s=study.dt_s,
                  channels=CRITERIA_CHANNELS)                      # load the kernels
    cpu = cpu_seconds()
    start = time.perf_counter()
    batch = simulate_many(models, motion, study.duration_s, study.output_s, dt_s=study.dt_s,
                          channels=CRITERIA_CHANNELS, on_failure='nan')
    sim_s = time.perf_counter() - start
    cpu = cpu_seconds() - cpu
    start = time.perf_counter()
    for m in range(len(models)):
        columns = {'time_s': batch.t_s}
        columns.update(zip(CRITERIA_CHANNELS, batch.data[m].T))
        evaluate_criteria(CriteriaInput.from_columns(columns), study.criteria)
    crit_s = time.perf_counter() - start
    return len(models) / sim_s, len(models) / crit_s, cpu


class PeakMemory:
    """Sample the resident memory of this process and its children; keep the peak."""

    def __init__(self, interval_s=0.2):
        self.interval_s = interval_s
        self.peak_bytes = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _total(self):
        me = psutil.Process()
        total = me.memory_info().rss
        for child in me.children(recursive=True):
            try:
                total += child.memory_info().rss
            except psutil.Error:
                pass
        return total

    def _run(self):
        while not self._stop.is_set():
            self.peak_bytes = max(self.peak_bytes, self._total())
            self._stop.wait(self.interval_s)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()


def _warm(study):
    design = make_design(study)
    chunk_rows(SweepContext.from_study(study), [0], design.rows(0, 1))
    return os.getpid()


def dask_run(client, study, folder):
    """Run ``study`` on ``client`` into ``folder``; return (summary, peak bytes, CPU s).

    The CPU time is that of the driver (client, scheduler, nannies) and the workers.
    """
    cpu = cpu_seconds()
    with PeakMemory() as memory:
        summary = run_study(study, folder, client=client, stream=sys.stdout)
    return summary, memory.peak_bytes, cpu_seconds() - cpu


ACTIVE_STUDY_FILE = os.path.join(HERE, '..', 'config', 'studies', 'active_restraint_seat.yaml')


BACKSETS = {'restraint.backset_mm': {'min': 30, 'max': 90, 'points': 18}}
SEATS = {'seat.seat.foam.force_at_10mm_n': {'min': 250, 'max': 1000, 'points': 18}}
ACTIVE_VARIANTS = (('rigid ride', False, BACKSETS), ('seat model', True, BACKSETS),
                   ('seat model, a new seat every run', True, SEATS))
"""(label, with the seat, factors): 18 runs each; the law's timing does not change a run's
cost, so the active and passive variants run the same factors."""


def active_variant(active, seat, factors):
    """Return the active restraint study's base, with or without its law and seat."""
    with open(ACTIVE_STUDY_FILE, encoding='utf-8') as stream:
        raw = yaml.safe_load(stream)
    raw['factors'] = factors
    if not active:
        del raw['active_restraint']
    if not seat:
        del raw['seat']
    return parse_study(raw, path=ACTIVE_STUDY_FILE, text=yaml.safe_dump(raw))


def active_vs_passive(repeats):
    """Print runs/s per core of active and passive runs (ACTIVE_VARIANTS)."""
    import numba

    numba.set_num_threads(1)
    for label, seat, factors in ACTIVE_VARIANTS:
        rates = {}
        for active in (False, True):
            study = active_variant(active, seat, factors)
            design = make_design(study)
            context = SweepContext.from_study(study)
            values = design.rows(0, design.n_runs)
            chunk_rows(context, [0], design.rows(0, 1))          # load the kernels
            best = None
            for _ in range(repeats):
                start = time.process_time()
                rows = chunk_rows(context, range(design.n_runs), values)
                cpu_s = time.process_time() - start
                best = cpu_s if best is None else min(best, cpu_s)
            assert all(r['ok'] for r in rows)
            rates[active] = design.n_runs / best
            print(f'{"active " if active else "passive"} restraint, {label}: '
                  f'{design.n_runs} runs, {best / design.n_runs * 1e3:.1f} ms CPU per run = '
                  f'{rates[active]:.1f} runs/s per core (best of {repeats}; simulate + '
                  'criteria + rows)')
        print(f'  active / passive throughput: {rates[True] / rates[False]:.3f} '
              f'(1 / {rates[False] / rates[True]:.1f}); load average '
              f'{os.getloadavg()[0]:.1f}')


BIG_STUDY_FILE = os.path.join(HERE, '..', 'config', 'studies', 'lab_lhs_restraint_100k.yaml')


def big_study(path, prefix_runs, workers):
    """Run the study file ``path`` whole and a ``prefix_runs`` version of it; print figures.

    The prefix is the same study with fewer runs (its own LHS of that size, same chunks):
    wall time scales with the runs, peak memory (driver + workers) with the chunk size.
    """
    from distributed import Client

    with open(path, encoding='utf-8') as stream:
        raw = yaml.safe_load(stream)
    cluster = local_cluster(workers)
    client = Client(cluster)
    try:
        with tempfile.TemporaryDirectory(prefix='bench_sweep_big_') as tmp:
            for runs in (prefix_runs, raw['design']['runs']):
                study = parse_study(dict(raw, design=dict(raw['design'], runs=runs),
                                         name=f'{raw["name"]}-{runs}'), path=path,
                                    text=yaml.safe_dump(raw))
                client.run(_warm, study)
                load = os.getloadavg()[0]
                folder = os.path.join(tmp, str(runs))
                summary, peak, _cpu = dask_run(client, study, folder)
                parts = os.path.join(folder, 'parts')
                disk = sum(os.path.getsize(os.path.join(parts, n)) for n in os.listdir(parts))
                print(f'{study.name}: {runs} runs in {summary.n_chunks} chunks of '
                      f'{raw["chunk_size"]}: {summary.wall_s:.1f} s wall '
                      f'({summary.runs_per_s:.1f} runs/s), peak RSS driver + {workers} '
                      f'workers {peak / 2**20:.0f} MiB, Parquet {disk / 2**20:.1f} MiB, '
                      f'{summary.failed_runs} failed, {len(summary.missing_chunks)} chunks '
                      f'missing; load average {load:.1f} at start, '
                      f'{os.getloadavg()[0]:.1f} at end', flush=True)
    finally:
        client.close()
        cluster.close()


def main():
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--runs', type=int, default=256, help='runs of the throughput design')
    parser.add_argument('--chunk-size', type=int, default=64)
    parser.add_argument('--sizes', default='512,2048', help='study sizes for wall/memory')
    parser.add_argument('--workers', type=int, default=os.cpu_count() or 1)
    parser.add_argument('--repeats', type=int, default=6)
    parser.add_argument('--active', action='store_true',
                        help='only: active restraint against passive runs, in process')
    parser.add_argument('--big-study', nargs='?', const=BIG_STUDY_FILE, metavar='STUDY',
                        help='only: run this study whole (default: the 100k-run LHS with the '
                             'restraint) after a --big-prefix-runs version of it')
    parser.add_argument('--big-prefix-runs', type=int, default=5000)
    args = parser.parse_args()
    if args.big_study:
        print(f'machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}')
        big_study(args.big_study, args.big_prefix_runs, args.workers)
        return 0
    if args.active:
        print(f'machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}')
        active_vs_passive(max(args.repeats, 1))
        return 0
    from distributed import Client

    cores = os.cpu_count()
    print(f'machine: {cores} cores, load average {os.getloadavg()[0]:.1f}')
    study = lab_study(args.runs, args.chunk_size)
    print(f'design: {study.name}, {args.runs} runs, {study.duration_s * 1e3:g} ms at '
          f'{study.output_s * 1e3:g} ms output, chunk {args.chunk_size}')
    start = time.perf_counter()
    cluster = local_cluster(args.workers)
    client = Client(cluster)
    client.run(_warm, study)
    print(f'LocalCluster of {args.workers} workers up and warm in '
          f'{time.perf_counter() - start:.1f} s (not in the throughput)')
    try:
        with tempfile.TemporaryDirectory(prefix='bench_sweep_') as tmp:
            # the driver's first study pays one-off costs (pyarrow imports pandas on its
            # first array: 0.7 s here), not throughput: a small study first
            dask_run(client, lab_study(2 * args.chunk_size, args.chunk_size),
                     os.path.join(tmp, 'warm'))
            sims, crits, dasks, cpu_ratios = [], [], [], []
            for rep in range(args.repeats):     # interleaved: the machine is shared
                folder = os.path.join(tmp, f'ratio{rep}')
                if rep % 2:     # every other pair Dask first: a drift favours neither
                    summary, _peak, dask_cpu = dask_run(client, study, folder)
                    sim_rate, crit_rate, raw_cpu = raw_throughput(study)
                else:
                    sim_rate, crit_rate, raw_cpu = raw_throughput(study)
                    summary, _peak, dask_cpu = dask_run(client, study, folder)
                sims.append(sim_rate)
                crits.append(crit_rate)
                dasks.append(summary.runs_per_s)
                cpu_ratios.append(raw_cpu / dask_cpu)
                print(f'repeat {rep}: raw simulate_many ({cores} numba threads) '
                      f'{sim_rate:.1f} runs/s, evaluate_criteria (serial) {crit_rate:.1f} '
                      f'runs/s, Dask end-to-end {summary.runs_per_s:.1f} runs/s; CPU per '
                      f'run raw {raw_cpu / args.runs * 1e3:.1f} ms, Dask (driver + workers) '
                      f'{dask_cpu / args.runs * 1e3:.1f} ms')
            pairs = sorted(d / r for d, r in zip(dasks, sims))
            print(f'pair ratios Dask / raw: {" ".join(f"{p:.2f}" for p in pairs)}; median '
                  f'{statistics.median(pairs):.2f} (target >= {TARGET_RATIO}); CPU per run '
                  f'raw / Dask: median {statistics.median(cpu_ratios):.2f} (the ratio the '
                  'throughput would have with both cores busy all the time)')
            raw_rate, crit_rate, dask_rate = max(sims), max(crits), max(dasks)
            both = 1.0 / (1.0 / raw_rate + 1.0 / crit_rate)
            print(f'best of {args.repeats}: Dask end-to-end (simulate + criteria + Parquet) '
                  f'{dask_rate:.1f} runs/s = {dask_rate / raw_rate:.2f} x raw simulate_many '
                  f'({raw_rate:.1f} runs/s; target >= {TARGET_RATIO}) = '
                  f'{dask_rate / both:.2f} x raw simulate_many + serial criteria in one '
                  f'process ({both:.1f} runs/s); load average now {os.getloadavg()[0]:.1f}')
            largest = None
            for size in (int(s) for s in args.sizes.split(',')):
                big = lab_study(size, args.chunk_size)
                summary, peak, _cpu = dask_run(client, big, os.path.join(tmp, f'lhs{size}'))
                parts = os.path.join(tmp, f'lhs{size}', 'parts')
                disk = sum(os.path.getsize(os.path.join(parts, n)) for n in os.listdir(parts))
                print(f'LHS {size} runs, chunk {args.chunk_size}: {summary.wall_s:.1f} s wall '
                      f'({summary.runs_per_s:.1f} runs/s), peak RSS driver + workers '
                      f'{peak / 2**20:.0f} MiB, Parquet {disk / 2**20:.2f} MiB, '
                      f'{summary.failed_runs} failed')
                largest = (size, summary.wall_s, disk)
            size, wall, disk = largest
            print(f'extrapolated (linear from {size} runs, NOT measured): '
                  f'{BIG_STUDY_RUNS} runs ~ {wall * BIG_STUDY_RUNS / size / 3600:.2f} h wall, '
                  f'~{disk * BIG_STUDY_RUNS / size / 2**20:.0f} MiB of Parquet; peak memory '
                  'stays that of one chunk per worker (see the sizes above)')
    finally:
        client.close()
        cluster.close()
    return 0


if __name__ == '__main__':
    np.seterr(all='ignore')
    sys.exit(main())
