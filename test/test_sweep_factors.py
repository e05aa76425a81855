"""Active-restraint and seat factors of a design sweep: rows equal their reference paths.

No cluster: a chunk runs in this process through ``runner.chunk_rows`` (the Dask task's
body). Active-restraint rows must equal ``core.loop.simulate_closed_loop`` (the function the
ROS closed loop equals bit for bit) + ``runner.evaluate_channels``; seat rows must equal
``simulate(model, SeatT1Motion(...))`` + ``evaluate_channels``; the references are built
from the files edited by hand, not through the factor groups. Runs are short (120 ms, 0.5 ms
output: 241 closed-loop samples).
"""

import dataclasses

import numpy as np
import pytest

from enm2d_ros.core.active_restraint import ActiveHeadRestraint, active_restraint_from_dict
from enm2d_ros.core.errors import InputDataError
from enm2d_ros.core.loop import output_samples, simulate_closed_loop
from enm2d_ros.core.parameters import load_model
from enm2d_ros.core.pulses import make_pulse, parse_pulse_spec
from enm2d_ros.core.restraint import load_restraint
from enm2d_ros.core.seat import SeatT1Motion, seat_from_dict
from enm2d_ros.core.simulate import simulate
from enm2d_ros.core.t1_motion import SeatRideMotion
from enm2d_ros.core.yaml_io import read_yaml
from enm2d_ros.resources import config_path, restraint_file
from enm2d_ros.sweep.design import make_design
from enm2d_ros.sweep.factors import resolve_case
from enm2d_ros.sweep.runner import (
    CRITERIA_CHANNELS,
    SweepContext,
    chunk_rows,
    evaluate_channels,
    evaluate_outputs,
    evaluate_run,
    simulate_cases,
)
from enm2d_ros.sweep.store import provenance
from enm2d_ros.sweep.study import StudyError, parse_study

PULSE = 'half_sine:peak_g=10,delta_v_kmh=10'

ACTIVE_STUDY = {
    'name': 'test-active-sweep',
    'model': 'v1',
    'pulse': PULSE,
    'restraint': 'passive_default',
    'active_restraint': 'default',
    'simulation': {'duration_ms': 120, 'output_ms': 0.5},
    'factors': {
        'active_restraint.delay_ms': {'levels': [0.0, 60.0]},
        'active_restraint.profile': {'levels': ['cycloidal', 'linear']},
        'restraint.backset_mm': {'levels': [60.0]},
    },
    'design': {'kind': 'grid'},
}

SEAT_STUDY = {
    'name': 'test-seat-sweep',
    'model': 'v1',
    'pulse': PULSE,
    'seat': 'lab_rigid_seat',
    'simulation': {'duration_ms': 120, 'output_ms': 0.5},
    'criteria': {'nic_contact_time_ms': 100},       # no restraint: NIC to 100 ms
    'factors': {
        'seat.torso.ramping.stiffness_npm': {'levels': [20000.0, 80000.0]},
        'seat.seat.foam.force_at_10mm_n': {'levels': [500.0]},
    },
    'design': {'kind': 'grid'},
}


def _rows(study):
    design = make_design(study)
    return chunk_rows(SweepContext.from_study(study), range(design.n_runs),
                      design.rows(0, design.n_runs))


def _expected(study, result):
    """Return the criteria and contact of a reference run, as a row holds them."""
    return evaluate_channels(result.t_s, {c: result[c] for c in CRITERIA_CHANNELS},
                             study.criteria)


def _file(folder, name):
    return read_yaml(config_path(folder, f'{name}.yaml'), folder)


def _seat(**fields):
    """Return the LAB seat with ``fields`` set by hand (``torso__mass_kg``: torso.mass_kg)."""
    raw = _file('seats', 'lab_rigid_seat')
    for path, value in fields.items():
        *sections, key = path.split('__')
        target = raw
        for section in sections:
            target = target[section]
        target[key] = value
    return seat_from_dict(raw, config_path('seats', 'lab_rigid_seat.yaml'))


def _law(**values):
    return ActiveHeadRestraint(active_restraint_from_dict(
        dict(_file('active_restraints', 'default'), **values), 'edited law'))


def _model(backset_mm=None):
    model = load_model(config_path('models', 'v1.yaml'))
    if backset_mm is None:
        return model
    return model.with_restraint(load_restraint(restraint_file('passive_default'),
                                               backset_mm=backset_mm))


def test_active_restraint_rows_equal_the_offline_closed_loop():
    study = parse_study(ACTIVE_STUDY, path='active.yaml')
    rows = _rows(study)
    assert len(rows) == 4 and all(r['ok'] for r in rows)
    motion = SeatRideMotion(make_pulse(parse_pulse_spec(PULSE)))
    samples = output_samples(motion, study.duration_s, study.output_s)
    passive = simulate(_model(60.0), motion, study.duration_s, study.output_s,
                       dt_s=study.dt_s)
    assert np.array_equal(samples.t_s, passive.t_s)     # the same time axis as simulate()
    for row in rows:
        law = _law(delay_ms=row['active_restraint.delay_ms'],
                   profile=row['active_restraint.profile'])
        result = simulate_closed_loop(_model(60.0), samples, law, dt_max_s=study.dt_s).result
        expected = _expected(study, result)
        assert {k: row[k] for k in expected} == expected     # exact, not approximate
        assert law.trigger_time_s is not None
    by_delay = {(r['active_restraint.delay_ms'], r['active_restraint.profile']): r
                for r in rows}
    for profile in ('cycloidal', 'linear'):
        early, late = by_delay[(0.0, profile)], by_delay[(60.0, profile)]
        # deployed at once the restraint meets the head earlier than deployed late
        assert early['contact_start_s'] < late['contact_start_s']
    # a law that deploys after the contact has started does not change the start
    passive_row = _expected(study, passive)
    assert by_delay[(60.0, 'linear')]['contact_start_s'] == passive_row['contact_start_s']


def test_seat_rows_equal_simulate_under_the_seat_model():
    study = parse_study(SEAT_STUDY, path='seat.yaml')
    rows = _rows(study)
    assert len(rows) == 2 and all(r['ok'] for r in rows)
    pulse = make_pulse(parse_pulse_spec(PULSE))
    motions = []
    for row in rows:
        seat = _seat(torso__ramping__stiffness_npm=row['seat.torso.ramping.stiffness_npm'],
                     seat__foam__force_at_10mm_n=row['seat.seat.foam.force_at_10mm_n'])
        motion = SeatT1Motion(seat, pulse, study.duration_s)
        motions.append(motion)
        result = simulate(_model(), motion, study.duration_s, study.output_s,
                          dt_s=study.dt_s)
        expected = _expected(study, result)
        assert {k: row[k] for k in expected} == expected     # exact, not approximate
    # the factor reaches T1: a stiffer ramping spring lets T1 rise less
    rise = [m.peaks()['t1_dz_max_mm'] for m in motions]
    assert rise[0] > rise[1]
    assert rows[0]['nkm_max'] != rows[1]['nkm_max']


def test_seat_and_active_restraint_rows_equal_the_closed_loop_on_the_seat_motion():
    raw = dict(ACTIVE_STUDY, seat='lab_rigid_seat',
               factors={'seat.torso.mass_kg': {'levels': [30.0]},
                        'active_restraint.travel_ms': {'levels': [25.0]}})
    study = parse_study(raw, path='both.yaml')
    (row,) = _rows(study)
    motion = SeatT1Motion(_seat(torso__mass_kg=30.0), make_pulse(parse_pulse_spec(PULSE)),
                          study.duration_s)
    law = _law(travel_ms=25.0)
    result = simulate_closed_loop(_model(50.0), output_samples(motion, study.duration_s,
                                                               study.output_s),
                                  law, dt_max_s=study.dt_s).result
    expected = _expected(study, result)
    assert row['ok'] and {k: row[k] for k in expected} == expected
    assert row['contact_start_s'] is not None


def test_a_run_whose_criteria_cannot_be_evaluated_fails_alone():
    """A chunk's runs are evaluated as one block; one bad run falls back to run by run."""
    raw = dict(SEAT_STUDY, restraint='passive_default', factors={
        'restraint.backset_mm': {'levels': [30.0, 60.0, 90.0]}},
        simulation={'duration_ms': 200, 'output_ms': 0.5})
    del raw['seat'], raw['criteria']
    study = parse_study(raw)
    design = make_design(study)
    context = SweepContext.from_study(study)
    values = design.rows(0, design.n_runs)
    cases = [resolve_case(study.base, {k: values[k][i] for k in study.factor_keys})
             for i in range(design.n_runs)]
    outputs = simulate_cases(cases, [cases[0].motion(study.duration_s)] * len(cases), context)
    good = evaluate_outputs(outputs, study.criteria)
    assert good == [evaluate_run(output, study.criteria) for output in outputs]
    assert good[0]['contact_start_s'] is not None        # the block saw the contact
    outputs[1].data[40, CRITERIA_CHANNELS.index('oc_fz_sae_n')] = np.inf
    results = evaluate_outputs(outputs, study.criteria)
    assert isinstance(results[1], InputDataError)
    assert 'channel fz_sae_n (column oc_fz_sae_n) has a non-finite value (inf) at sample 40' \
        in str(results[1])
    assert [results[0], results[2]] == [good[0], good[2]]
    # runs 0 and 2 of the call without run 1 (its simulation failed): rows copied, not a slice
    assert evaluate_outputs([outputs[0], outputs[2]], study.criteria) == [good[0], good[2]]


def test_equal_seats_share_a_motion_key_and_other_seats_do_not():
    study = parse_study(SEAT_STUDY, path='seat.yaml')
    base = study.base
    same = dataclasses.replace(base, seat=_seat())
    assert same.motion_key() == base.motion_key()
    other = dataclasses.replace(base, seat=_seat(torso__mass_kg=30.0))
    assert other.motion_key() != base.motion_key()


def test_provenance_names_the_active_restraint_and_seat_files():
    raw = dict(ACTIVE_STUDY, seat='lab_rigid_seat')
    study = parse_study(raw, path='both.yaml')
    files = provenance(study, make_design(study))['files']
    assert files['active_restraint']['path'] == config_path('active_restraints',
                                                            'default.yaml')
    assert files['seat']['path'] == config_path('seats', 'lab_rigid_seat.yaml')
    assert all(len(files[role]['sha256']) == 64 for role in ('active_restraint', 'seat'))


@pytest.mark.parametrize('base, changes, key, why', [
    ('active', {'restraint': None}, 'active_restraint', 'give the study key "restraint"'),
    ('active', {'active_restraint': 'no_such_law'}, 'active_restraint', 'no_such_law'),
    ('active', {'factors': {'active_restraint.stroke_mm': {'min': 1, 'max': 2}}},
     'factors.active_restraint.stroke_mm', "unknown key 'stroke_mm'"),
    ('active', {'factors': {'active_restraint.name': {'levels': ['x']}}},
     'factors.active_restraint.name', "unknown key 'name'"),
    ('active', {'factors': {'active_restraint.delay_ms': {'min': -5, 'max': 5}}},
     'factors.active_restraint.delay_ms', 'delay_ms: must be >= 0'),
    ('active', {'factors': {'active_restraint.profile': {'levels': ['cubic']}}},
     'factors.active_restraint.profile', 'profile: expected one of'),
    ('seat', {'factors': {'active_restraint.delay_ms': {'min': 0, 'max': 5}}},
     'factors.active_restraint.delay_ms', 'need an active restraint'),
    ('seat', {'seat': 'no_such_seat'}, 'seat', 'no_such_seat'),
    ('seat', {'factors': {'seat.torso.mass_lb': {'min': 60, 'max': 80}}},
     'factors.seat.torso.mass_lb', "'torso.mass_lb' is not a numeric field"),
    ('seat', {'factors': {'seat.torso.motion': {'levels': ['held']}}},
     'factors.seat.torso.motion', 'is not a numeric field'),
    ('seat', {'factors': {'seat.torso.t1_from_hip_mm': {'levels': [500.0]}}},
     'factors.seat.torso.t1_from_hip_mm', 'is not a numeric field'),
    ('seat', {'factors': {'seat.torso.mass_kg': {'min': -1, 'max': 30}}},
     'factors.seat.torso.mass_kg', 'torso.mass_kg: must be > 0'),
    ('active', {'factors': {'seat.torso.mass_kg': {'min': 20, 'max': 30}}},
     'factors.seat.torso.mass_kg', 'need a seat'),
])
def test_bad_active_restraint_or_seat_study_is_refused_naming_the_key(base, changes, key,
                                                                      why):
    raw = dict(ACTIVE_STUDY if base == 'active' else SEAT_STUDY, **changes)
    raw = {k: v for k, v in raw.items() if v is not None}
    with pytest.raises(StudyError) as error:
        parse_study(raw, path='s.yaml')
    assert str(error.value).startswith(f's.yaml: {key}'), str(error.value)
    assert why in str(error.value)
