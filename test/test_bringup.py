"""`enm2d bringup` / `enm2d demo`: the network as three processes, stopped cleanly."""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time

import pytest
import ros_fixtures

from enm2d_ros.commands import bringup
from enm2d_ros.core.errors import ParameterError


def _args(**given):
    parser = argparse.ArgumentParser()
    bringup.add_arguments(parser)
    args = parser.parse_args([])
    for key, value in given.items():
        setattr(args, key, value)
    return args


def test_once_stops_a_node_still_running_long_after_another_ended(tmp_path, monkeypatch):
    """A node stuck after its run (seen once: 10 min at 100 % CPU) is stopped and named."""
    monkeypatch.setattr(bringup, 'ONCE_GRACE_S', 1.0)
    commands = [('ends', [sys.executable, '-c', 'pass']),
                ('stuck', [sys.executable, '-c', 'import time; time.sleep(120)'])]
    outcome = bringup.launch(commands, str(tmp_path), once=True, timeout_s=100)
    assert outcome['stuck'] == ['stuck'] and not outcome['timed_out']
    assert outcome['codes']['ends'] == 0 and outcome['codes']['stuck'] == -2  # SIGINT
    assert outcome['wall_s'] < 30


def test_overrides_become_node_qualified_parameters(tmp_path):
    args = _args(pulse='half_sine:peak_g=8,delta_v_kmh=8', duration_s=0.2, rtf=1.0,
                 model='models/v1b.yaml', set=['enm2d_criteria:filter_enabled:=true'])
    overrides = bringup.overrides_from_args(args)
    assert ('enm2d_pulse_generator', 'pulse', 'half_sine:peak_g=8,delta_v_kmh=8') in overrides
    assert ('enm2d_pulse_generator', 'real_time_factor', '1.0') in overrides
    commands = dict(bringup.node_commands(os.path.join('config', 'nodes'), overrides, True,
                                          str(tmp_path)))
    generator = commands['enm2d_pulse_generator']
    assert generator[1:3] == ['-m', 'enm2d_ros.nodes.pulse_generator']
    assert '--params-file' in generator
    assert 'enm2d_pulse_generator:duration_s:=0.2' in generator
    assert 'enm2d_pulse_generator:exit_after_run:=true' in generator
    assert 'enm2d_dynamics:model_file:=models/v1b.yaml' in commands['enm2d_dynamics']
    criteria = commands['enm2d_criteria']
    assert 'enm2d_criteria:filter_enabled:=true' in criteria
    assert f'enm2d_criteria:output_json:={tmp_path}/criteria.json' in criteria
    assert list(commands) == ['enm2d_dynamics', 'enm2d_criteria', 'enm2d_pulse_generator']


@pytest.mark.parametrize('item, words', [('enm2d_criteria:filter_enabled=true', 'expected'),
                                         ('nobody:x:=1', "unknown node 'nobody'")])
def test_bad_overrides_are_refused(item, words, tmp_path):
    with pytest.raises(ParameterError, match=words):
        bringup.node_commands('config/nodes', bringup.overrides_from_args(_args(set=[item])),
                              True, str(tmp_path))


def _alive_with(text):
    alive = []
    for pid, _ppid, _pgid in ros_fixtures.live_processes():
        try:
            with open(f'/proc/{pid}/cmdline', 'rb') as handle:
                cmdline = handle.read().decode(errors='replace')
        except OSError:
            continue        # ended meanwhile
        if text in cmdline:
            alive.append(pid)
    return alive


def test_realtime_priorities_put_the_generator_above_the_other_nodes():
    assert bringup.realtime_priorities(0) == {}
    assert bringup.realtime_priorities(50) == {'enm2d_pulse_generator': 50,
                                               'enm2d_dynamics': 49, 'enm2d_criteria': 49,
                                               'enm2d_active_head_restraint': 49}
    for bad in (1, 100, -3):
        with pytest.raises(ParameterError, match=f'--realtime-priority {bad}: expected 2 to'):
            bringup.realtime_priorities(bad)


def test_a_refused_realtime_priority_is_reported_with_what_it_needs():
    # priority 200 is outside SCHED_FIFO's range on Linux: the child refuses it, as it
    # refuses any priority to a process without CAP_SYS_NICE or RLIMIT_RTPRIO
    with pytest.raises(ParameterError, match='on SCHED_FIFO priority 200 .*CAP_SYS_NICE'):
        bringup.start_node([sys.executable, '-c', 'pass'], 200)


def test_a_node_process_runs_on_sched_fifo_with_every_thread(tmp_path):
    probe = ('import os, threading; t = threading.Thread(target=lambda: print('
             'os.sched_getscheduler(0), os.sched_getparam(0).sched_priority)); t.start(); '
             't.join(); print(os.sched_getscheduler(0), os.sched_getparam(0).sched_priority)')
    try:
        process = bringup.start_node([sys.executable, '-c', probe], 7,
                                     stdout=subprocess.PIPE, text=True)
    except ParameterError as error:
        pytest.skip(f'this machine refuses SCHED_FIFO to this user: {error}')
    out, _ = process.communicate(timeout=30)
    assert out.split('\n')[:2] == [f'{os.SCHED_FIFO} 7'] * 2, out


@pytest.mark.ros
def test_demo_runs_the_network_once_and_prints_the_criteria(ros_processes, tmp_path):
    out = tmp_path / 'demo'
    process = ros_processes.start_python('demo', ['-m', 'enm2d_ros.cli', 'demo', '--out',
                                                  str(out)])
    assert process.wait(timeout_s=240) == 0, process.output()
    text = process.output()
    assert 'STAND-IN' in text and 'HIC15' in text and 'overall status' in text
    assert 'exit statuses' in text and "'enm2d_pulse_generator': 0" in text
    with open(out / 'criteria.json', encoding='utf-8') as handle:
        report = json.load(handle)
    assert report['valid'] is True and report['n_samples'] == 3001
    assert report['hic15'] > 0 and report['nkm_max'] > 0
    # the recorder ran: every per-sample topic of the run is in the bag, and the node's
    # criteria equal the offline computation on the bag's T1 motion
    from enm2d_ros.bags.reader import BagReader
    from enm2d_ros.commands.demo import BAG_NAME
    with BagReader(out / BAG_NAME) as bag:
        counts = {topic.name: topic.message_count for topic in bag.info().topics}
    for topic in ('/enm2d/t1_motion', '/enm2d/joint_states', '/enm2d/upper_neck_wrench',
                  '/enm2d/head_accel', '/enm2d/body_poses'):
        assert counts[topic] == 3001, (topic, counts)
    assert 'within 1e-06' in text, text
    # per degree (the default) the head extension peaks and rebounds within the 300 ms
    line = re.search(r'peak extension (-?[\d.]+) deg at (\d+) ms, (-?[\d.]+) deg at 300 ms',
                     text)
    assert line, text
    peak_deg, peak_ms, end_deg = float(line[1]), int(line[2]), float(line[3])
    assert -90 < peak_deg < -30 and 80 < peak_ms < 200 and end_deg > 0.85 * peak_deg, line[0]
    # the paper's Table 6 beside this run, HIC36 (a in m/s^2) beside hic36_mps2_comparison
    rows = {name: re.search(rf'^  {re.escape(name)} +\[0; 300\] ms +(.*)$', text, re.M)
            for name in ('TNO-HBM (reference), paper', 'ENM-2D (final), paper',
                         'this run: ENM-2D V5B, network')}
    assert all(rows.values()), text
    assert rows['TNO-HBM (reference), paper'][1].split() == [
        '127.1', '-', '0.0291', '0', '0.1596', '0.3284']
    assert rows['ENM-2D (final), paper'][1].split()[0] == '137.7'
    ours = rows['this run: ENM-2D V5B, network'][1].split()
    assert ours[:2] == [f"{report['hic36_mps2_comparison']:.4g}", f"{report['hic36']:.4g}"]
    assert 'T1 rides rigidly' in text and 'stand-in' in text
    assert (out / 'report' / 'index.html').is_file()
    assert _alive_with(str(out)) == [], 'a node of the demo is still running'


@pytest.mark.ros
def test_ctrl_c_stops_every_node(ros_processes, tmp_path):
    out = tmp_path / 'up'
    params = tmp_path / 'params'      # in every node's command line: finds them in /proc
    shutil.copytree(os.path.join(os.path.dirname(__file__), '..', 'config', 'nodes'), params)
    process = ros_processes.start_python('bringup', [
        '-m', 'enm2d_ros.cli', 'bringup', '--out', str(out), '--params-dir', str(params),
        '--duration-s', '0.2'])
    log = out / 'logs' / 'enm2d_criteria.log'
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline:
        if log.exists() and 'run 1 criteria' in log.read_text():
            break
        assert process.returncode is None, process.output()
        time.sleep(0.2)
    else:
        raise AssertionError('the run did not end:\n' + process.output())
    nodes = _alive_with(str(params))
    assert len(nodes) == 4, 'bringup and its 3 nodes stay up after a run without --once'
    code = ros_processes.stop(process)
    assert process.stopped_by == 'SIGINT' and code == 130, process.output()
    assert _alive_with(str(params)) == []
    for name in ('enm2d_dynamics', 'enm2d_criteria', 'enm2d_pulse_generator'):
        assert f"'{name}': 0" in process.output()


@pytest.mark.ros
def test_the_t1_motion_of_a_bag_drives_the_network_to_the_recorded_outputs(ros_processes,
                                                                           tmp_path):
    """Replay the reference bag's T1 motion through the generator: same outputs, recorded.

    The shipped bag was computed on another machine, and results can differ between CPUs in
    their last bits (numba compiles for the host CPU; glibc picks its sin/cos/exp variant by
    CPU features, an FMA one where the CPU has FMA). Seen: 1.2e-11 relative, 8e-16 absolute,
    on an AMD EPYC against the bag.
    Within 1e-9 of each signal's peak passes that and fails any change of model or input;
    network == offline bit for bit on one machine is test_network's.
    """
    import numpy as np

    from enm2d_ros.bags.convert import read_series
    from enm2d_ros.bags.reader import BagReader

    reference = os.path.join(os.path.dirname(__file__), '..', 'bags',
                             'enm2d_v5b_lab_standin_synthetic')
    out = tmp_path / 'replay'
    process = ros_processes.start_python('bringup', [
        '-m', 'enm2d_ros.cli', 'bringup', '--once', '--t1-bag', reference, '--duration-s', '0',
        '--model', 'models/v5b.yaml', '--out', str(out), '--record', str(out),
        '--bag-name', 'replay'])
    assert process.wait(timeout_s=240) == 0, process.output()
    for topic in ('/enm2d/joint_states', '/enm2d/upper_neck_wrench', '/enm2d/head_accel'):
        with BagReader(reference) as bag:
            recorded = read_series(bag, topic)
        with BagReader(out / 'replay') as bag:
            replayed = read_series(bag, topic)
        assert np.array_equal(recorded.t_s, replayed.t_s), topic
        for name, values in vars(recorded).items():
            if isinstance(values, np.ndarray) and values.dtype.kind == 'f':
                # per column: each channel against its own peak
                scale = np.max(np.abs(values), axis=0, keepdims=True)
                excess = np.abs(getattr(replayed, name) - values) - 1e-9 * scale
                assert not (excess > 0.0).any(), f'{topic} {name}: differs from the bag'
