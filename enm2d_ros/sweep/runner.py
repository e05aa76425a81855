"""One chunk of a sweep: resolve each run's case, simulate, evaluate the criteria, make rows.

:func:`run_chunk` is the Dask task; it needs only its arguments (the
:class:`SweepContext` carries the base model itself, not its file) and returns the chunk
as the bytes of one Parquet file (and its count of failed runs). A run is exactly
``simulate()`` followed by :func:`evaluate_channels` (``evaluate_criteria(
CriteriaInput.from_result(result), config)`` with the NIC window ended at the run's end of
head-restraint contact when there is one, as the seat tests do): ``simulate_many`` runs
the same compiled function per model, and :func:`evaluate_outputs` evaluates a chunk's
runs in blocks with the same result (tested).

A run with an active head restraint (study key ``active_restraint``) is a closed loop: its
T1 motion sampled at the output times (``loop.output_samples``) goes through
``loop.simulate_closed_loop(model, samples, ActiveHeadRestraint(law))``, the function the
ROS closed loop equals bit for bit, sample by sample in Python (a Stepper), then the same
:func:`evaluate_channels`. Those runs cost ~26 us per sample (about 4x a passive run's
share of the chunk's compiled ``simulate_many`` call; docs/sweep.md "Active head
restraint"). A run with a seat model (study key ``seat``) takes the seat model's T1 motion
(``SeatT1Motion``), built once per distinct pulse and seat of a chunk.

A run that cannot be built (a pulse or parameter value its class refuses), that blows up
(``simulate_many(on_failure='nan')`` status) or whose criteria cannot be evaluated is a row
with ``ok`` false and ``failure_reason``; the other runs of its chunk are unaffected.
"""

import dataclasses
import os
from dataclasses import replace

import numba
import numpy as np
import pyarrow as pa

from enm2d_ros.core.active_restraint import ActiveHeadRestraint
from enm2d_ros.core.criteria import (
    CriteriaInput,
    evaluate_criteria,
    evaluate_criteria_many,
    head_restraint_contact,
)
from enm2d_ros.core.criteria.inputs import OPTIONAL_COLUMNS, REQUIRED_COLUMNS
from enm2d_ros.core.errors import Enm2dError
from enm2d_ros.core.loop import output_samples, simulate_closed_loop
from enm2d_ros.core.outputs import CHANNEL_INDEX
from enm2d_ros.core.simulate import simulate_many
from enm2d_ros.sweep.factors import resolve_case
from enm2d_ros.sweep.store import CONTACT_KEYS, result_schema, table_to_parquet_bytes

CRITERIA_CHANNELS = tuple(c for c in REQUIRED_COLUMNS[1:] + OPTIONAL_COLUMNS
                          if c in CHANNEL_INDEX) + ('contact_fn_n',)
"""Simulator channels a row is made of (the criteria's, as CriteriaInput.from_result keeps
them, and the contact's normal force)."""


@dataclasses.dataclass(frozen=True, eq=False)
class SweepContext:
    """What every chunk of a study needs (sent with each task; a few kB).

    Attributes
    ----------
    base : factors.Case
    factors : tuple of study.Factor
    duration_s, output_s, dt_s : float
    criteria : CriteriaConfig
    """

    base: object
    factors: tuple
    duration_s: float
    output_s: float
    dt_s: float
    criteria: object

    @classmethod
    def from_study(cls, study):
        """Return the context of ``study``."""
        return cls(base=study.base, factors=study.factors, duration_s=study.duration_s,
                   output_s=study.output_s, dt_s=study.dt_s, criteria=study.criteria)


@dataclasses.dataclass(frozen=True, eq=False)
class RunOutput:
    """The simulated channels of one run (CRITERIA_CHANNELS) and its status.

    The run is row ``index`` of ``batch`` (runs, samples, channels): its ``simulate_many``
    call's output, so that the runs of a chunk reach the criteria as one block without a
    copy, or a block of its own (a closed loop). None when the run failed.
    """

    t_s: np.ndarray | None
    batch: np.ndarray | None
    index: int
    ok: bool
    reason: str
    failure_time_s: float

    @property
    def data(self):
        """Return the run's channels, (samples, channels)."""
        return self.batch[self.index]


def _failure_reason(message):
    # simulate_many's messages start with 'model <index in the batch>: ': meaningless here
    head, sep, rest = message.partition(': ')
    return rest if sep and head.startswith('model ') and head[6:].isdigit() else message


def simulate_cases(cases, motions, context):
    """Simulate ``cases`` (``motions[i]`` is case i's T1 motion); return RunOutputs.

    One ``simulate_many`` call for the whole chunk, one T1 motion per model: each model is
    stepped on its own motion's grid inside the kernel (equal to a loop of ``simulate``), and
    a motion object shared by several cases (the same pulse) is planned once.
    """
    batch = simulate_many([case.model for case in cases], list(motions),
                          context.duration_s, context.output_s, dt_s=context.dt_s,
                          channels=CRITERIA_CHANNELS, on_failure='nan')
    return [RunOutput(batch.t_s, batch.data, j, bool(batch.ok[j]),
                      _failure_reason(batch.messages[j]), float(batch.failure_time_s[j]))
            for j in range(len(cases))]


def simulate_closed_loop_case(case, motion, context, samples_of=None):
    """Simulate a case with an active head restraint in the loop; return its RunOutput.

    ``simulate_closed_loop(case.model, output_samples(motion, ...),
    ActiveHeadRestraint(case.active_restraint))``: the loop steps from output sample to
    output sample, the law called at each (core/loop.py), its rows the output rows.
    ``samples_of``: a dict keeping each motion's samples (``id(motion)``) for the chunk's
    other runs on it (1.2 ms a motion of 200 ms at 0.1 ms output).
    """
    samples_of = {} if samples_of is None else samples_of
    try:
        if id(motion) not in samples_of:
            samples_of[id(motion)] = output_samples(motion, context.duration_s,
                                                    context.output_s)
        result = simulate_closed_loop(case.model, samples_of[id(motion)],
                                      ActiveHeadRestraint(case.active_restraint),
                                      dt_max_s=context.dt_s).result
    except Enm2dError as error:
        return RunOutput(None, None, 0, False, str(error), getattr(error, 'time_s', None))
    columns = [result.channels.index(name) for name in CRITERIA_CHANNELS]
    return RunOutput(result.t_s, result.data[np.newaxis, :, columns], 0, True, '',
                     float('nan'))


def evaluate_channels(t_s, channels, config):
    """Return a row's contact (CONTACT_KEYS) and criteria (REPORT_KEYS) from its channels.

    ``channels`` maps channel name -> samples (CRITERIA_CHANNELS; a SimulationResult's
    ``result[name]`` gives the same). With head-restraint contact, the NIC window ends at
    T-HRC(end) (``_contact_row``); without, at t0 + config.nic_window_s or the study's
    ``nic_contact_time_ms``. The reference of a run's row: a chunk evaluates its runs as
    one block (:func:`evaluate_outputs`), with the same result.
    """
    inp = CriteriaInput.from_columns(dict(channels, time_s=t_s))   # ignores contact_fn_n
    row, contact_time_s = _contact_row(inp.t_s, inp.contact_active, channels['contact_fn_n'])
    if contact_time_s is not None:
        config = replace(config, nic_contact_time_s=contact_time_s)
    row.update(evaluate_criteria(inp, config).to_dict())
    return row


def evaluate_run(output, config):
    """Return the contact and criteria dict (CONTACT_KEYS, REPORT_KEYS) of a finished run."""
    channels = np.ascontiguousarray(output.data.T)    # one copy, then a row per channel
    return evaluate_channels(output.t_s, dict(zip(CRITERIA_CHANNELS, channels)), config)


def _simulate(cases, motions, context):
    """RunOutputs of ``cases``: fixed restraints in one simulate_many call, active ones looped."""
    outputs = [None] * len(cases)
    batch = [j for j, case in enumerate(cases) if case.active_restraint is None]
    if batch:
        for j, output in zip(batch, simulate_cases([cases[j] for j in batch],
                                                   [motions[j] for j in batch], context)):
            outputs[j] = output
    samples_of = {}     # the motions outlive it: ids stay unique
    for j, case in enumerate(cases):
        if case.active_restraint is not None:
            outputs[j] = simulate_closed_loop_case(case, motions[j], context, samples_of)
    return outputs


def chunk_rows(context, run_ids, values):
    """Return the rows (dicts, schema order) of runs ``run_ids`` with factor ``values``.

    Parameters
    ----------
    context : SweepContext
    run_ids : sequence of int
    values : dict
        Factor key -> list of values, one per run.
    """
    keys = [f.key for f in context.factors]
    rows = []
    cases, motions, built = [], [], []
    motion_cache = {}
    for i, run_id in enumerate(run_ids):
        row = {'run_id': int(run_id)}
        row.update((key, values[key][i]) for key in keys)
        row.update(ok=False, failure_reason=None, failure_time_s=None)
        rows.append(row)
        try:
            case = resolve_case(context.base, {key: values[key][i] for key in keys})
            key = case.motion_key()
            if key not in motion_cache:
                motion_cache[key] = case.motion(context.duration_s)
        except Enm2dError as error:
            row['failure_reason'] = f'run not built: {error}'
            continue
        cases.append(case)
        motions.append(motion_cache[key])
        built.append(i)
    finished = []
    for i, output in zip(built, _simulate(cases, motions, context)):
        if output.ok:
            finished.append((i, output))
        else:
            rows[i]['failure_reason'] = f'simulation failed: {output.reason}'
            rows[i]['failure_time_s'] = output.failure_time_s
    evaluated = evaluate_outputs([output for _, output in finished], context.criteria)
    for (i, _), result in zip(finished, evaluated):
        if isinstance(result, Enm2dError):
            rows[i]['failure_reason'] = f'criteria not evaluated: {result}'
        else:
            rows[i].update(result, ok=True)
    return rows


def evaluate_outputs(outputs, config):
    """Return each finished run's contact and criteria dict, or the error that stopped it.

    The runs of one simulate_many call are evaluated in blocks of CRITERIA_BLOCK_RUNS
    (``evaluate_criteria_many``, equal to :func:`evaluate_run` of each, bit for bit: tested
    against it); when a block raises (a check, or a criterion that cannot be evaluated for
    one of its runs), run by run, so that only the runs at fault fail. A closed-loop run is
    a block of one.
    """
    results = [None] * len(outputs)
    groups = {}
    for k, output in enumerate(outputs):
        groups.setdefault(id(output.batch), []).append(k)
    blocks = [members[b:b + CRITERIA_BLOCK_RUNS] for members in groups.values()
              for b in range(0, len(members), CRITERIA_BLOCK_RUNS)]
    for members in blocks:
        try:
            block = _evaluate_block([outputs[k] for k in members], config)
        except Enm2dError:
            block = []
            for k in members:
                try:
                    block.append(evaluate_run(outputs[k], config))
                except Enm2dError as error:
                    block.append(error)
        for k, result in zip(members, block):
            results[k] = result
    return results


CRITERIA_BLOCK_RUNS = 16
"""Runs evaluated as one block. Measured on the LAB LHS design (3,001 samples, 13 channels,
chunks of 64): 0.55 ms per run in blocks of 8 or 16, 0.69 ms in one block of 64 (its
channels' strided passes no longer stay in cache) and 0.70 ms run by run."""


def _evaluate_block(outputs, config):
    """Return the rows (CONTACT_KEYS, REPORT_KEYS) of finished runs on one time base."""
    t_s, batch = outputs[0].t_s, outputs[0].batch
    index = [output.index for output in outputs]      # a copy only where runs failed
    first = index[0]
    runs = (batch[first:first + len(index)] if index == list(range(first, first + len(index)))
            else batch[index])
    flags = (runs[:, :, CRITERIA_CHANNELS.index('contact_active')]
             if 'contact_active' in CRITERIA_CHANNELS else None)
    force = runs[:, :, CRITERIA_CHANNELS.index('contact_fn_n')]
    rows, contact_times_s = [], []
    for k in range(len(outputs)):
        row, contact_time_s = _contact_row(t_s, None if flags is None else flags[k], force[k])
        rows.append(row)
        contact_times_s.append(contact_time_s)
    for row, report in zip(rows, evaluate_criteria_many(t_s, runs, CRITERIA_CHANNELS, config,
                                                        contact_times_s)):
        row.update(report.to_dict())
    return rows


def _contact_row(t_s, contact_active, contact_fn_n):
    """Return a run's CONTACT_KEYS and the end of its NIC window (None: the config's).

    With head-restraint contact, the NIC window ends at T-HRC(end), the last sample of the
    first contact phase (the rear-impact criteria's definition, core/criteria/rear_impact.py).
    """
    contact = head_restraint_contact(t_s, contact_active)
    row = dict.fromkeys(CONTACT_KEYS)
    if not contact.in_contact:
        return row, None
    row.update(contact_start_s=contact.t_start_s, contact_end_s=contact.t_end_s,
               contact_fn_max_n=float(np.max(contact_fn_n)))
    return row, contact.t_end_s if contact.t_end_s > t_s[0] else None


def rows_table(rows, chunk, factors):
    """Return ``rows`` as an Arrow table of the results schema (missing keys are null)."""
    schema = result_schema(factors)
    columns = []
    for field in schema:
        if field.name == 'chunk':
            columns.append(pa.array([chunk] * len(rows), field.type))
            continue
        columns.append(pa.array([row.get(field.name) for row in rows], field.type))
    return pa.Table.from_arrays(columns, schema=schema)


_numba_share = []
"""The numba threads of this process's tasks, once read (empty: not read yet; 0: none given)."""


def apply_numba_threads():
    """Run this thread's numba kernels on ``NUMBA_NUM_THREADS`` of the environment (if set).

    numba reads the variable on import; a LocalCluster worker gets it from its Nanny after
    that import (a spawned worker re-imports the driver's main module first, and ``enm2d``
    imports numba), so numba had taken its default, the cores: 2 threads per worker on 2
    cores, 4 busy threads on 2 cores. ``numba.set_num_threads`` (per thread, at most
    ``numba.config.NUMBA_NUM_THREADS``) applies it. numba reads the variable again at each
    compilation and refuses a value other than the one it started its threads with (a
    kernel compiled in a worker failed so), so the first call puts that value back in the
    environment and keeps the share here. Where numba read the share on import, as on a
    ``dask worker`` started with it, this changes nothing.
    """
    if not _numba_share:
        wanted = os.environ.get('NUMBA_NUM_THREADS', '')
        share = int(wanted) if wanted.isdigit() else 0
        _numba_share.append(min(share, numba.config.NUMBA_NUM_THREADS))
        if share:
            os.environ['NUMBA_NUM_THREADS'] = str(numba.config.NUMBA_NUM_THREADS)
    if _numba_share[0] > 0:
        numba.set_num_threads(_numba_share[0])


def run_chunk(context, chunk, start, values):
    """Dask task: runs ``start`` .. ``start + n - 1`` of chunk ``chunk``.

    Returns ``(parquet_bytes, failed_runs)``: the part, and how many of its rows have ``ok``
    false (the driver counts them for the progress line without reading the part back).
    """
    apply_numba_threads()
    n = len(next(iter(values.values())))
    rows = chunk_rows(context, range(start, start + n), values)
    failed = sum(1 for row in rows if not row['ok'])
    return table_to_parquet_bytes(rows_table(rows, chunk, context.factors)), failed

