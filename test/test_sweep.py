"""Design sweeps on Dask: rows equal simulate() + evaluate_criteria, resume, a lost worker.

One LocalCluster of two worker processes serves the whole module (starting worker
processes costs tens of seconds on a loaded 2-core machine); it is closed at the end and
its processes are checked to be gone. Runs are short (150 ms, 0.5 ms output).
"""

import argparse
import dataclasses
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml

from enm2d_ros.commands import sweep as sweep_command
from enm2d_ros.core.criteria import CriteriaInput, evaluate_criteria, head_restraint_contact
from enm2d_ros.core.errors import InputDataError, SimulationError
from enm2d_ros.core.restraint import load_restraint
from enm2d_ros.core.simulate import contact_interval, simulate
from enm2d_ros.resources import restraint_file
from enm2d_ros.sweep import analysis
from enm2d_ros.sweep.cluster import local_cluster, run_study
from enm2d_ros.sweep.design import make_design
from enm2d_ros.sweep.factors import resolve_case
from enm2d_ros.sweep.report import write_sweep_report
from enm2d_ros.sweep.runner import SweepContext, chunk_rows
from enm2d_ros.sweep.store import ResultStore
from enm2d_ros.sweep.study import StudyError, load_study, parse_study

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

STUDY = {
    'name': 'test-sweep',
    'model': 'v1',
    'pulse': 'half_sine:peak_g=10,delta_v_kmh=10',
    'simulation': {'duration_ms': 150, 'output_ms': 0.5},
    'factors': {
        'pulse.delta_v_kmh': {'min': 8, 'max': 12},
        'model.B2_C7/T1': {'min': 0.3, 'max': 0.5},
        # 0.05 rad: the run stops at the joint limit -> a failed row with its reason
        'model.joint_limit_rad': {'levels': [3.0, 0.05]},
    },
    'design': {'kind': 'lhs', 'runs': 12, 'seed': 11},
    'chunk_size': 3,
}

RESTRAINT_STUDY = {
    'name': 'test-restraint-sweep',
    'model': 'v1',
    'pulse': 'half_sine:peak_g=10,delta_v_kmh=10',
    'restraint': 'passive_default',
    'simulation': {'duration_ms': 150, 'output_ms': 0.5},
    'factors': {
        'restraint.backset_mm': {'levels': [20.0, 80.0]},
        'restraint.k_npm': {'levels': [40000.0, 80000.0]},
    },
    'design': {'kind': 'grid'},
    'chunk_size': 2,
}


def _write_study(path, **changes):
    raw = dict(STUDY, **changes)
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


def _pids_alive(pids):
    alive = []
    for pid in pids:
        try:
            with open(f'/proc/{pid}/stat', encoding='ascii') as handle:
                if handle.read().rsplit(')', 1)[1].split()[0] != 'Z':
                    alive.append(pid)
        except OSError:
            pass
    return alive


def _stop_resource_tracker():
    # The worker processes were spawned, which started multiprocessing's resource tracker,
    # a child of pytest that would otherwise live to the end of the session (and fail the
    # survivor check). Python has no public call to end it: _stop is what its own tests
    # use; this fails loudly if it goes away.
    from multiprocessing import resource_tracker

    resource_tracker._resource_tracker._stop()


@pytest.fixture(scope='module')
def client():
    from distributed import Client

    cluster = local_cluster(2)
    dask_client = Client(cluster)
    seen = set(dask_client.run(os.getpid).values())
    dask_client.seen_worker_pids = seen
    yield dask_client
    seen.update(dask_client.run(os.getpid).values())
    dask_client.close()
    cluster.close()
    _stop_resource_tracker()
    deadline = time.monotonic() + 20.0
    while _pids_alive(seen) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert _pids_alive(seen) == [], 'Dask processes survived the cluster'


@pytest.fixture(scope='module')
def finished(client, tmp_path_factory):
    folder = tmp_path_factory.mktemp('sweep')
    study = load_study(_write_study(folder / 'study.yaml'))
    summary = run_study(study, folder / 'out', client=client)
    return study, folder / 'out', summary


def _row_dicts(table):
    return table.to_pylist()


def test_every_run_is_one_row_and_equals_simulate_plus_criteria(finished):
    study, out, summary = finished
    assert summary.n_runs == 12 and summary.computed_chunks == (0, 1, 2, 3)
    table = ResultStore(out).read_results()
    rows = _row_dicts(table)
    assert [r['run_id'] for r in rows] == list(range(12))
    ok = [r for r in rows if r['ok']]
    failed = [r for r in rows if not r['ok']]
    assert ok and failed
    assert summary.failed_runs == len(failed)
    for row in ok[:2] + failed[:1]:
        values = {key: row[key] for key in study.factor_keys}
        case = resolve_case(study.base, values)
        if row['ok']:
            result = simulate(case.model, case.motion(study.duration_s), study.duration_s,
                              study.output_s, dt_s=study.dt_s)
            expected = evaluate_criteria(CriteriaInput.from_result(result),
                                         study.criteria).to_dict()
            assert {k: row[k] for k in expected} == expected     # exact, not approximate
            assert row['failure_reason'] is None
        else:
            with pytest.raises(SimulationError) as error:
                simulate(case.model, case.motion(study.duration_s), study.duration_s,
                         study.output_s, dt_s=study.dt_s)
            assert row['failure_reason'] == f'simulation failed: {error.value}'
            assert 'rotated past options.joint_limit_rad' in row['failure_reason']
            assert row['failure_time_s'] == pytest.approx(error.value.time_s, abs=1e-12)
            assert row['nic'] is None and row['status'] is None


def test_folder_holds_study_design_and_provenance(finished):
    study, out, _summary = finished
    assert (out / 'study.yaml').read_text() == study.text
    record = ResultStore(out).provenance()
    assert record['design']['seed'] == 11 and record['design']['n_runs'] == 12
    assert len(record['files']['model']['sha256']) == 64
    assert record['libraries']['dask'] and record['libraries']['pyarrow']
    design = pq.read_table(out / 'design.parquet')
    assert design.column('run_id').to_pylist() == list(range(12))
    expected = make_design(study).columns['pulse.delta_v_kmh']
    assert np.array_equal(design.column('pulse.delta_v_kmh').to_numpy(), expected)


def test_resume_computes_only_the_missing_chunks(finished, client):
    study, out, _summary = finished
    store = ResultStore(out)
    before = _row_dicts(store.read_results())
    os.remove(store.part_path(1))
    os.remove(store.part_path(3))
    summary = run_study(study, out, client=client)
    assert summary.computed_chunks == (1, 3)
    assert summary.computed_runs == 6
    assert _row_dicts(store.read_results()) == before
    again = run_study(study, out, client=client)
    assert again.computed_chunks == () and again.computed_runs == 0


def test_resume_refuses_a_different_study(finished, client, tmp_path):
    _study, out, _summary = finished
    other = load_study(_write_study(tmp_path / 'other.yaml', name='another'))
    with pytest.raises(InputDataError, match='different study'):
        run_study(other, out, client=client)


def test_restraint_study_rows_equal_simulate_and_carry_the_contact(client, tmp_path):
    study = parse_study(RESTRAINT_STUDY, path=str(tmp_path / 'restraint.yaml'))
    run_study(study, tmp_path / 'out', client=client)
    rows = _row_dicts(ResultStore(tmp_path / 'out').read_results())
    assert len(rows) == 4 and all(r['ok'] for r in rows)
    row = rows[1]
    restraint = load_restraint(restraint_file('passive_default'),
                               backset_mm=row['restraint.backset_mm'])
    restraint = restraint.with_values({'k_npm': row['restraint.k_npm']})
    model = study.base.model.with_restraint(restraint)
    case = resolve_case(study.base, {key: row[key] for key in study.factor_keys})
    result = simulate(model, case.motion(study.duration_s), study.duration_s, study.output_s,
                      dt_s=study.dt_s)
    start_s, _last_s = contact_interval(result)
    window = head_restraint_contact(result.t_s, result['contact_active'])
    assert window.t_start_s == start_s
    config = dataclasses.replace(study.criteria, nic_contact_time_s=window.t_end_s)
    expected = evaluate_criteria(CriteriaInput.from_result(result), config).to_dict()
    assert {k: row[k] for k in expected} == expected     # exact, not approximate
    assert row['nic_window_end_s'] == window.t_end_s < study.duration_s
    assert (row['contact_start_s'], row['contact_end_s']) == (start_s, window.t_end_s)
    assert row['contact_fn_max_n'] == float(result['contact_fn_n'].max()) > 0.0
    # a smaller backset: the head reaches the restraint earlier (same stiffness)
    by_factors = {(r['restraint.backset_mm'], r['restraint.k_npm']): r for r in rows}
    for k_npm in (40000.0, 80000.0):
        assert (by_factors[(20.0, k_npm)]['contact_start_s']
                < by_factors[(80.0, k_npm)]['contact_start_s'])


def test_active_restraint_and_seat_study_on_the_cluster_equals_its_chunk_in_process(
        client, tmp_path):
    # the law, the seat and their files' mappings travel to the workers inside the context
    raw = dict(RESTRAINT_STUDY, active_restraint='default', seat='lab_rigid_seat',
               factors={'active_restraint.delay_ms': {'levels': [0.0, 30.0]},
                        'seat.torso.mass_kg': {'levels': [30.0]}})
    study = parse_study(raw, path=str(tmp_path / 'active.yaml'))
    run_study(study, tmp_path / 'out', client=client)
    rows = _row_dicts(ResultStore(tmp_path / 'out').read_results())
    design = make_design(study)
    local = chunk_rows(SweepContext.from_study(study), range(2), design.rows(0, 2))
    assert [r['ok'] for r in rows] == [True, True]
    assert rows == [dict(row, chunk=0) for row in local]
    assert rows[0]['contact_start_s'] < rows[1]['contact_start_s']


def test_sweep_command_on_a_scheduler_address(client, tmp_path):
    path = _write_study(tmp_path / 'study.yaml',
                        design={'kind': 'grid'}, chunk_size=2,
                        factors={'pulse.delta_v_kmh': {'min': 8, 'max': 12, 'points': 2},
                                 'model.spring_angle_unit': {'levels': ['rad', 'deg']}})
    args = argparse.Namespace(study=str(path), out=str(tmp_path / 'out'),
                              scheduler=client.scheduler.address, workers=None)
    assert sweep_command.run(args) == 0
    rows = _row_dicts(ResultStore(tmp_path / 'out').read_results())
    assert [(r['pulse.delta_v_kmh'], r['model.spring_angle_unit']) for r in rows] == [
        (8.0, 'rad'), (8.0, 'deg'), (12.0, 'rad'), (12.0, 'deg')]
    assert all(r['ok'] for r in rows)


def test_sweep_report_page(finished, tmp_path):
    _study, out, _summary = finished
    page = write_sweep_report(out, tmp_path / 'report', dpi=40)
    html = open(page, encoding='utf-8').read()
    for text in ('Best designs by nic', 'Main effects', 'Trade-off: nic against nkm_max',
                 'Failed runs', 'joint_limit_rad', 'need design kind saltelli'):
        assert text in html
    for name in ('tradeoff.png', 'main_effects.png'):
        assert (tmp_path / 'report' / name).is_file()
        assert f'src="{name}"' in html


def test_a_killed_worker_loses_no_row(client, tmp_path):
    study = load_study(_write_study(tmp_path / 'study.yaml', chunk_size=1))
    killed = []

    def kill_one_worker(chunk, dask_client):
        if not killed:
            pids = dask_client.run(os.getpid)
            dask_client.seen_worker_pids.update(pids.values())
            pid = sorted(pids.values())[0]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    summary = run_study(study, tmp_path / 'out', client=client, on_part=kill_one_worker)
    assert killed
    assert summary.missing_chunks == ()
    table = ResultStore(tmp_path / 'out').read_results()
    assert table.column('run_id').to_pylist() == list(range(12))
    assert sorted(os.listdir(tmp_path / 'out' / 'parts')) == [
        f'chunk-{c:06d}.parquet' for c in range(12)]


NUMBA_THREADS_SCRIPT = """
import numba   # a main module importing numba, as the enm2d command and the benchmarks do
from distributed import Client

from enm2d_ros.sweep.cluster import local_cluster
from enm2d_ros.sweep.design import make_design
from enm2d_ros.sweep.runner import SweepContext, run_chunk
from enm2d_ros.sweep.study import load_study


def threads_after_a_chunk(study):
    run_chunk(SweepContext.from_study(study), 0, 0, make_design(study).rows(0, 1))
    numba.njit(lambda x: x + 1)(1)     # a compilation after it (a kernel not in the cache)
    return numba.get_num_threads()


if __name__ == '__main__':
    study = load_study('config/studies/quick_severity.yaml')
    cluster = local_cluster(2)
    client = Client(cluster)
    print(sorted(f.result() for f in [client.submit(threads_after_a_chunk, study, pure=False,
                                                    workers=[w]) for w in client.nthreads()]))
    client.close()
    cluster.close()
    numba.njit(lambda x: x + 1)(1)     # this process's numba still compiles
"""


def test_local_workers_run_numba_on_their_share_of_the_cores(tmp_path):
    """Each local worker's tasks run numba on cores // workers threads (local_cluster).

    Also when the driver's main module imports numba: a spawned worker re-imports it before
    the Nanny's env arrives, so numba launched its default (2 threads a worker on 2 cores);
    and the driver's own numba is left as it was (it refuses a changed thread count).
    """
    script = tmp_path / 'driver.py'
    script.write_text(NUMBA_THREADS_SCRIPT)
    env = dict(os.environ, PYTHONPATH=REPO)
    env.pop('NUMBA_NUM_THREADS', None)
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          env=env, cwd=REPO, timeout=180)
    assert done.returncode == 0, done.stderr[-2000:]
    share = max(1, (os.cpu_count() or 1) // 2)
    assert done.stdout.strip().splitlines()[-1] == str([share, share])


# ------------------------------------------------------------------ no cluster needed

def test_local_cluster_settings_are_dask_settings():
    """Each key local_cluster sets is one Dask knows (a renamed key would be set unread)."""
    import dask
    import distributed  # noqa: F401  (its settings join Dask's on import)

    from enm2d_ros.sweep.cluster import LOCAL_CLUSTER_CONFIG

    for key in LOCAL_CLUSTER_CONFIG:
        dask.config.get(key)      # KeyError for a key Dask does not have


@pytest.mark.parametrize('changes, key, why', [
    ({'factors': {'model.B9_C7/T1': {'min': 1, 'max': 2}}}, 'factors.model.B9_C7/T1',
     'not a design variable'),
    ({'factors': {'sled.backset_mm': {'min': 1, 'max': 2}}}, 'factors.sled.backset_mm',
     "unknown factor group 'sled'"),
    ({'factors': {'pulse.delta_v_kmh': {'min': 12, 'max': 12}}}, 'factors.pulse.delta_v_kmh',
     'empty range'),
    ({'factors': {'pulse.delta_v_kmh': {'levels': []}}}, 'factors.pulse.delta_v_kmh.levels',
     'non-empty list'),
    ({'factors': {'pulse.rise_ms': {'min': 1, 'max': 2}}}, 'factors.pulse.rise_ms',
     "unknown key 'rise_ms'"),
    ({'design': {'kind': 'montecarlo', 'runs': 4, 'seed': 1}}, 'design.kind', 'expected one'),
    ({'design': {'kind': 'sobol', 'runs': 12, 'seed': 1}}, 'design.runs', 'power of 2'),
    ({'design': {'kind': 'lhs', 'runs': 12}}, 'design.seed', 'needs a seed'),
    ({'design': {'kind': 'grid'}}, 'factors.pulse.delta_v_kmh.points', 'needs points'),
    ({'simulation': {'duration_ms': -5}}, 'simulation.duration_ms', 'must be > 0'),
    ({'report': {'tradeoff': ['nic', 'speed']}}, 'report.tradeoff', 'unknown criterion'),
    ({'sweep': 1}, 'sweep', 'unknown key'),
])
def test_bad_study_is_refused_naming_the_key(tmp_path, changes, key, why):
    path = _write_study(tmp_path / 'bad.yaml', **changes)
    with pytest.raises(StudyError) as error:
        load_study(path)
    message = str(error.value)
    assert message.startswith(f'{path}: {key}'), message
    assert why in message


@pytest.mark.parametrize('changes, key, why', [
    ({'factors': {'restraint.stiffness_npm': {'min': 1, 'max': 2}}},
     'factors.restraint.stiffness_npm', "unknown key 'stiffness_npm'"),
    ({'factors': {'restraint.law': {'levels': ['table']}}}, 'factors.restraint.law',
     'not a number'),
    ({'factors': {'restraint.backset_mm': {'min': -200, 'max': 50}}},
     'factors.restraint.backset_mm', 'more than -head_radius_mm'),
    ({'restraint': 'no_such_restraint'}, 'restraint', 'no_such_restraint'),
    ({'criteria': {'nic_contact_time_ms': 80}}, 'criteria.nic_contact_time_ms',
     'end of contact'),
])
def test_bad_restraint_study_is_refused_naming_the_key(changes, key, why):
    raw = dict(RESTRAINT_STUDY, **changes)
    with pytest.raises(StudyError) as error:
        parse_study(raw, path='s.yaml')
    assert str(error.value).startswith(f's.yaml: {key}'), str(error.value)
    assert why in str(error.value)


def test_restraint_factor_needs_a_restraint():
    raw = dict(STUDY, factors={'restraint.backset_mm': {'min': 20, 'max': 60}})
    with pytest.raises(StudyError, match=r'factors\.restraint\.backset_mm: .*needs? a '
                                         r'restraint'):
        parse_study(raw, path='s.yaml')


def test_design_is_reproducible_and_saltelli_has_n_d_plus_2_runs():
    study = parse_study(dict(STUDY, design={'kind': 'saltelli', 'base_runs': 8, 'seed': 3}),
                        path='s.yaml')
    first, second = make_design(study), make_design(study)
    assert first.n_runs == 8 * (3 + 2)
    for key in study.factor_keys:
        assert np.array_equal(first.columns[key], second.columns[key])
    delta_v = first.columns['pulse.delta_v_kmh']
    assert delta_v.min() >= 8 and delta_v.max() <= 12
    assert set(first.columns['model.joint_limit_rad']) == {3.0, 0.05}


def test_non_dominated_front():
    a = np.array([1.0, 2.0, 3.0, 2.0, np.nan, 0.5])
    b = np.array([3.0, 2.0, 1.0, 3.0, 0.0, 4.0])
    # (2, 3) is beaten by (2, 2); NaN never on the front
    assert analysis.non_dominated(a, b).tolist() == [True, True, True, False, False, True]


def test_sobol_indices_of_a_known_function():
    import pyarrow as pa
    from SALib.sample import sobol as saltelli

    problem = {'num_vars': 3, 'names': ['a', 'b', 'c'], 'bounds': [[0.0, 1.0]] * 3}
    u = saltelli.sample(problem, 256, calc_second_order=False, seed=1)
    y = 4.0 * u[:, 0] + 1.0 * u[:, 1] ** 2      # c has no effect
    table = pa.table({'a': u[:, 0], 'b': u[:, 1], 'c': u[:, 2], 'nic': y})
    result = analysis.sobol_indices(table, ['a', 'b', 'c'], 256, 'nic', seed=1)
    # Var(4a) = 16/12, Var(b^2) = 4/45: S1 = ST (additive)
    total = 16 / 12 + 4 / 45
    assert result.s1 == pytest.approx([16 / 12 / total, 4 / 45 / total, 0.0], abs=0.05)
    assert result.st == pytest.approx([16 / 12 / total, 4 / 45 / total, 0.0], abs=0.05)
    short = analysis.sobol_indices(table.slice(0, 100), ['a', 'b', 'c'], 256, 'nic', 1)
    assert 'of the 1280 runs' in short


def test_shipped_studies_load():
    folder = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                          'config', 'studies')
    names = sorted(n for n in os.listdir(folder) if n.endswith('.yaml'))
    assert 'quick_severity.yaml' in names
    for name in names:
        study = load_study(os.path.join(folder, name))
        assert make_design(study).n_runs >= 18
