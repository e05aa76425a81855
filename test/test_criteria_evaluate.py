"""evaluate_criteria, CriteriaInput, the CSV reader and `enm2d criteria`; bad input rejected."""

import json
import re
from dataclasses import replace

import numpy as np
import pytest
from criteria_signals import synthetic_columns
from scipy.integrate import cumulative_trapezoid

from enm2d_ros.cli import main
from enm2d_ros.core.conventions import STANDARD_GRAVITY_MPS2
from enm2d_ros.core.criteria import (
    REPORT_KEYS,
    ChannelFilterClasses,
    CriteriaConfig,
    CriteriaInput,
    evaluate_criteria,
    evaluate_criteria_many,
    hic,
    nic,
    nkm,
    read_criteria_csv,
)
from enm2d_ros.core.errors import InputDataError, ParameterError


@pytest.fixture(scope='module')
def record():
    return synthetic_columns()


def write_csv(path, columns, n=None):
    names = list(columns)
    rows = np.column_stack([columns[c] for c in names])[:n]
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write('# synthetic record made by the test suite\n')
        stream.write(','.join(names) + '\n')
        for row in rows:
            stream.write(','.join(repr(float(v)) for v in row) + '\n')
    return path


def test_report_has_the_stable_keys_and_agrees_with_the_single_criteria(record):
    inp = CriteriaInput.from_columns(record)
    report = evaluate_criteria(inp)
    d = report.to_dict()
    assert tuple(d) == REPORT_KEYS
    json.dumps(d)
    a_g = np.hypot(record['head_cg_ax_mps2'], record['head_cg_az_mps2']) / STANDARD_GRAVITY_MPS2
    h36 = hic(record['time_s'], a_g, 0.036)
    assert (d['hic36'], d['hic36_t1_s'], d['hic36_t2_s']) == (h36.value, h36.t1_s, h36.t2_s)
    assert d['hic15'] == hic(record['time_s'], a_g, 0.015).value
    n = nkm(record['time_s'], record['oc_fx_sae_n'], record['oc_my_sae_nm'])
    assert (d['nfa'], d['nfa_t_s'], d['nep'], d['nkm_max']) == (
        n.nfa.value, n.nfa.t_s, n.nep.value, n.max_value)
    assert d['nic'] == nic(record['time_s'], record['t1_ax_mps2'], record['oc_ax_mps2']).value
    assert d['filtered'] is False


def test_mps2_comparison_is_the_hic36_expression_with_acceleration_in_mps2(record):
    d = evaluate_criteria(CriteriaInput.from_columns(record)).to_dict()
    a_mps2 = np.hypot(record['head_cg_ax_mps2'], record['head_cg_az_mps2'])
    assert d['hic36_mps2_comparison'] == pytest.approx(
        hic(record['time_s'], a_mps2, 0.036).value, rel=1e-12)
    assert d['hic36_mps2_comparison'] == pytest.approx(d['hic36'] * 9.80665 ** 2.5, rel=1e-15)


def test_filtering_changes_the_values_and_unfiltered_classes_pass_through(record):
    inp = CriteriaInput.from_columns(record)
    raw = evaluate_criteria(inp).to_dict()
    filtered = evaluate_criteria(inp, CriteriaConfig(filter_enabled=True)).to_dict()
    assert filtered['filtered'] is True
    assert filtered['nic'] < raw['nic']          # CFC 60 smooths the noisy accelerations
    off = ChannelFilterClasses(head_accel_cfc=None, neck_force_cfc=None, neck_moment_cfc=None,
                               nic_accel_cfc=None, nic_velocity_cfc=None)
    none = evaluate_criteria(inp, CriteriaConfig(filter_enabled=True, filter_classes=off))
    assert none.to_dict() | {'filtered': False} == raw


def test_statuses_follow_the_threshold_table(record):
    d = evaluate_criteria(CriteriaInput.from_columns(record)).to_dict()
    assert d['hic36_status'] == 'OK'                # single-digit HIC36
    assert d['nic_status'] == 'ERROR'               # ~26 m^2/s^2 > 15
    assert d['status'] == 'ERROR'


def test_nic_is_not_evaluated_without_t1_and_oc_accelerations(record):
    columns = {k: v for k, v in record.items() if not k.startswith(('t1_', 'oc_a', 'oc_v'))}
    d = evaluate_criteria(CriteriaInput.from_columns(columns)).to_dict()
    assert d['nic'] is None and d['nic_t_s'] is None and d['nic_status'] == 'NOT_EVALUATED'


def test_given_velocity_source_needs_velocities(record):
    columns = {k: v for k, v in record.items() if not k.endswith('_vx_mps')}
    with pytest.raises(InputDataError, match='nic_velocity_source is "given"'):
        evaluate_criteria(CriteriaInput.from_columns(columns),
                          CriteriaConfig(nic_velocity_source='given'))


def test_from_result_reads_a_simulation_result(record):
    class FakeResult:
        t_s = record['time_s']
        channels = tuple(record)

        def __getitem__(self, name):
            return record[name]

    inp = CriteriaInput.from_result(FakeResult())
    assert inp.has_nic_accelerations and inp.has_nic_velocities
    np.testing.assert_array_equal(inp.my_sae_nm, record['oc_my_sae_nm'])


@pytest.mark.parametrize('change, message', [
    (lambda c: c.update(head_cg_ax_mps2=np.where(np.arange(3001) == 17, np.nan, 1.0)),
     r'head_ax_mps2 \(column head_cg_ax_mps2\) has a non-finite value \(nan\) at sample 17 '
     r'\(t = 0.0017 s\)'),
    (lambda c: c.update(oc_fz_sae_n=np.where(np.arange(3001) == 5, np.inf, 1.0)),
     r'fz_sae_n \(column oc_fz_sae_n\) has a non-finite value \(inf\) at sample 5'),
    (lambda c: c.update(time_s=np.concatenate((c['time_s'][:10], [0.0005], c['time_s'][11:]))),
     r'not sorted: sample 10 \(t = 0.0005 s\) comes after sample 9'),
    (lambda c: c.update(time_s=np.concatenate((c['time_s'][:10], c['time_s'][9:10],
                                               c['time_s'][11:]))),
     r'duplicated time: samples 9 and 10 are both at t = 0.0009 s'),
    (lambda c: c.update(oc_my_sae_nm=c['oc_my_sae_nm'][:-1]),
     r'my_sae_nm \(column oc_my_sae_nm\) has 3000 samples but the time base has 3001'),
    (lambda c: c.pop('oc_fx_sae_n'), r'missing column\(s\): oc_fx_sae_n'),
    (lambda c: c.pop('oc_ax_mps2'), r't1_ax_mps2 is given without oc_ax_mps2'),
])
def test_bad_input_is_rejected_with_the_channel_and_sample(record, change, message):
    columns = dict(record)
    change(columns)
    with pytest.raises(InputDataError, match=message):
        CriteriaInput.from_columns(columns)


@pytest.mark.parametrize('duration_s, message', [
    (0.010, 'too short for the 15 ms HIC window'),
    (0.030, 'too short for the 36 ms HIC window'),
    (0.100, 'too short for the NIC window'),
])
def test_records_too_short_for_a_window_are_rejected(duration_s, message):
    columns = synthetic_columns(duration_s=duration_s)
    with pytest.raises(InputDataError, match=message):
        evaluate_criteria(CriteriaInput.from_columns(columns))


def test_filtering_needs_uniform_sampling():
    columns = synthetic_columns(duration_s=0.2, jitter=0.2)
    inp = CriteriaInput.from_columns(columns)
    evaluate_criteria(inp)      # exact HIC on non-uniform samples: fine unfiltered
    with pytest.raises(InputDataError, match='channel filtering needs uniform sampling'):
        evaluate_criteria(inp, CriteriaConfig(filter_enabled=True))


def test_unknown_filter_class_is_rejected():
    with pytest.raises(ParameterError, match='ChannelFilterClasses.head_accel_cfc = 100 is not '
                                             'a J211 channel frequency class'):
        ChannelFilterClasses(head_accel_cfc=100)


@pytest.mark.parametrize('kwargs, message', [
    ({'hic36_window_s': 0.0}, 'hic36_window_s must be positive'),
    ({'filter_classes': {'head_accel_cfc': 1000}}, 'must be a ChannelFilterClasses'),
    ({'nic_velocity_source': 'guess'}, 'nic_velocity_source must be one of'),
    ({'filter_enabled': 1}, 'filter_enabled must be a bool'),
])
def test_bad_configuration_is_rejected(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        CriteriaConfig(**kwargs)


def test_csv_round_trip_gives_the_same_report(tmp_path, record):
    path = write_csv(tmp_path / 'run.csv', record)
    from_csv = evaluate_criteria(read_criteria_csv(path)).to_dict()
    direct = evaluate_criteria(CriteriaInput.from_columns(record)).to_dict()
    assert from_csv == direct


@pytest.mark.parametrize('edit, message', [
    (lambda lines: lines.__setitem__(1, lines[1].replace('oc_fz_sae_n', 'oc_fz_n')),
     r'line 2: missing column\(s\) oc_fz_sae_n'),
    (lambda lines: lines.__setitem__(40, lines[40].replace(lines[40].split(',')[3], 'abc', 1)),
     r"line 41, column oc_fx_sae_n: 'abc' is not a number"),
    (lambda lines: lines.__setitem__(7, lines[7].replace(lines[7].split(',')[5], 'nan', 1)),
     r"line 8, column oc_my_sae_nm: 'nan' is not finite"),
    (lambda lines: lines.__setitem__(30, lines[29]),
     r'line 31: time_s = 0.0027 is duplicated'),
    (lambda lines: lines.__setitem__(12, lines[12] + ',1.0'),
     r'line 13: 11 fields, the header has 10'),
])
def test_bad_csv_is_rejected_with_line_and_column(tmp_path, record, edit, message):
    path = write_csv(tmp_path / 'bad.csv', record)
    lines = path.read_text().splitlines()
    edit(lines)
    path.write_text('\n'.join(lines) + '\n')
    with pytest.raises(InputDataError, match=message):
        read_criteria_csv(path)


def test_csv_not_utf8_is_rejected_with_the_file(tmp_path, record):
    path = write_csv(tmp_path / 'latin.csv', record)
    path.write_bytes(path.read_bytes() + '# caf\xe9\n'.encode('latin-1'))
    with pytest.raises(InputDataError, match='latin.csv: not UTF-8 text'):
        read_criteria_csv(path)


def test_cli_json_prints_the_stable_keys(tmp_path, record, capsys):
    path = write_csv(tmp_path / 'run.csv', record)
    assert main(['criteria', str(path), '--json']) == 0
    printed = json.loads(capsys.readouterr().out)
    assert tuple(printed) == REPORT_KEYS
    assert printed == evaluate_criteria(CriteriaInput.from_columns(record)).to_dict()


def test_cli_table_lists_every_criterion_with_times(tmp_path, record, capsys):
    path = write_csv(tmp_path / 'run.csv', record)
    assert main(['criteria', str(path), '--filter']) == 0
    out = capsys.readouterr().out
    d = evaluate_criteria(CriteriaInput.from_columns(record),
                          CriteriaConfig(filter_enabled=True)).to_dict()
    assert 'J211-filtered' in out
    for label in ('HIC15', 'HIC36', 'comparison only, not HIC', 'Nkm nfa', 'Nkm nea',
                  'Nkm nfp', 'Nkm nep', 'Nkm max', 'NIC max', 'Nij ntf', 'Nij nte', 'Nij ncf',
                  'Nij nce', 'Nij max'):
        assert label in out
    assert f'{d["hic36_t1_s"] * 1e3:.3f} .. {d["hic36_t2_s"] * 1e3:.3f}' in out
    assert f'{d["nfa_t_s"] * 1e3:.3f}' in out


def test_cli_table_says_where_nic_s_velocity_came_from(tmp_path, record, capsys):
    """With velocity columns in the CSV the default still integrates, and the table says so."""
    columns = dict(record)
    t = columns['time_s']
    columns['t1_vx_mps'] = cumulative_trapezoid(columns['t1_ax_mps2'], t, initial=0.0)
    columns['oc_vx_mps'] = 0.5 * columns['t1_vx_mps']           # not the integral: differs
    path = write_csv(tmp_path / 'run.csv', columns)
    for extra, source in (([], 'integrate'), (['--nic-velocity', 'given'], 'given')):
        assert main(['criteria', str(path), *extra]) == 0
        table = capsys.readouterr().out
        assert main(['criteria', str(path), '--json', *extra]) == 0
        d = json.loads(capsys.readouterr().out)
        assert d['nic_velocity_source'] == source
        assert f'NIC v_rel source: {source} (' in table
        nic_row = next(line for line in table.splitlines() if line.startswith('NIC max'))
        assert f'{d["nic"]:.6g}' in nic_row
        if source == 'integrate':
            assert 'integrated from a_rel' in nic_row and 'were not used' in table
        else:
            assert 'from the CSV velocities' in nic_row and 'were not used' not in table
    assert 'thresholds: config/criteria_thresholds.yaml' in table


def test_cli_reports_bad_input_and_exits_2(tmp_path, capsys):
    path = tmp_path / 'empty.csv'
    path.write_text('time_s,head_cg_ax_mps2\n0,1\n')
    assert main(['criteria', str(path)]) == 2
    assert 'missing column(s)' in capsys.readouterr().err


# ------------------------------------------------- several records at once (sweep chunks)

def _records(n=4, contact=False):
    records = [synthetic_columns(seed=seed) for seed in range(n)]
    if contact:           # a contact phase of its own in each record
        for k, rec in enumerate(records):
            t = rec['time_s']
            rec['contact_active'] = ((t >= 0.05 + 0.01 * k) & (t <= 0.12 + 0.005 * k)) * 1.0
    return records


def _block(records):
    """Return (data, channels) of the records, as simulate_many's BatchResult holds them."""
    channels = [c for c in records[0] if c != 'time_s'] + ['head_cg_theta_rad']
    data = np.stack([np.column_stack([rec[c] for c in channels[:-1]]
                                     + [np.full(rec['time_s'].size, np.nan)])
                     for rec in records])       # a channel the criteria do not use: ignored
    return data, channels


def _same_report(a, b):
    assert a.to_dict() == b.to_dict()        # exact, not approximate
    for field in ('head_resultant_g', 'nkm', 'nkm_case', 'nij', 'v_rel_mps', 'nic_m2ps2'):
        assert np.array_equal(getattr(a.signals, field), getattr(b.signals, field))


@pytest.mark.parametrize('config', [
    CriteriaConfig(), CriteriaConfig(nic_velocity_source='given'),
    CriteriaConfig(filter_enabled=True), CriteriaConfig(nic_contact_time_s=0.08)],
    ids=['integrate', 'given velocities', 'filtered', 'contact time'])
def test_many_records_equal_one_at_a_time(config):
    records = _records(contact=True)
    times = [0.09, None, 0.1, 0.11]
    many = evaluate_criteria_many(records[0]['time_s'], *_block(records), config, times)
    for rec, time_s, report in zip(records, times, many):
        one = evaluate_criteria(CriteriaInput.from_columns(rec), config if time_s is None
                                else replace(config, nic_contact_time_s=time_s))
        _same_report(report, one)


def test_many_records_without_nic_channels_or_contact_times():
    records = [{k: v for k, v in rec.items() if k[:2] not in ('t1', 'oc') or 'sae' in k}
               for rec in _records(3)]
    many = evaluate_criteria_many(records[0]['time_s'], *_block(records))
    for rec, report in zip(records, many):
        assert report.nic is None
        _same_report(report, evaluate_criteria(CriteriaInput.from_columns(rec)))


def _drop(name):
    def change(data, channels):
        k = channels.index(name)
        return np.delete(data, k, axis=2), channels[:k] + channels[k + 1:]
    return change


def _set(name, where, value):
    def change(data, channels):
        data[where + (channels.index(name),)] = value
        return data, channels
    return change


@pytest.mark.parametrize('change, message', [
    (_drop('oc_my_sae_nm'), 'missing column(s): oc_my_sae_nm'),
    (_set('oc_fz_sae_n', (2, 17), np.nan),
     'record 2: channel fz_sae_n (column oc_fz_sae_n) has a non-finite value (nan) at sample 17'),
    (lambda data, channels: (data[:, :-1], channels),
     'the records must have shape (records >= 1, 3001 samples, 11 channels), got (4, 3000, 11)'),
    (lambda data, channels: (data[:0], channels), 'got (0, 3001, 11)'),
    (_drop('oc_vx_mps'), 't1_vx_mps is given without oc_vx_mps'),
    (_set('contact_active', (1, 600), 0.5),
     'record 1: channel contact_active: sample 600 (t = 0.06 s) is 0.5'),
])
def test_bad_block_is_rejected_naming_the_record_and_channel(change, message):
    records = _records(contact=True)
    data, channels = change(*_block(records))
    with pytest.raises(InputDataError, match=re.escape(message)):
        evaluate_criteria_many(records[0]['time_s'], data, channels)


def test_one_contact_time_per_record_is_needed():
    records = _records(2)
    with pytest.raises(InputDataError, match='nic_contact_times_s has 3 values for 2 records'):
        evaluate_criteria_many(records[0]['time_s'], *_block(records),
                               nic_contact_times_s=[None] * 3)


def test_a_resultant_that_overflows_is_rejected(record):
    columns = dict(record, head_cg_ax_mps2=np.full_like(record['time_s'], 1.5e308),
                   head_cg_az_mps2=np.full_like(record['time_s'], 1.5e308))
    with np.errstate(over='ignore'), pytest.raises(
            InputDataError, match='resultant head acceleration overflows at sample 0'):
        evaluate_criteria(CriteriaInput.from_columns(columns))
