"""The node network in separate processes: time to first result, throughput, real time.

0. Time to first result: ``enm2d bringup --once`` run as a user runs it (the console script,
   from the repository folder, warm kernel cache), repeated: wall time from the command to
   the first line of the criteria table on its output and to its exit, median of the
   repeats, with the machine's load average and the CPU the command and its nodes used.
   Target: table <= 5 s.
   Each repeat runs twice, with the package's Fast DDS profile (config/dds/, the default)
   and with Fast DDS's own defaults, alternating.
0b. Discovery of a late node: a latched publisher, a subscriber started ``--late-s`` later
   in another process; time from the subscriber's node creation to its match (publisher
   count 1), with the package's profile and with Fast DDS's defaults, alternating.
1. 300 ms of the LAB stand-in at 10 kHz (3001 samples), real-time factor 0, three
   processes (``enm2d bringup --once``), repeated: wall time of the run (first sample
   published to every sample handled) and of the whole bringup (process start to exit),
   samples/s, and whether every sample reached the criteria (lossless). Target: run <= 5 s.
2. Real-time factor 1.0 at 1 kHz, 10 runs in one network: missed deadlines (a sample
   published more than one period after it was due), publish lateness p50/p99, and the
   per-step latency p50/p99: from the generator writing T1 sample k to the dynamics writing
   its JointState for k (DDS source timestamps, one system clock; one hop through the
   dynamics), and the CPU each process used.

Run: ``python tools/ros_isolated.py -- python bench/bench_network.py [--repeats 3]``.
Numbers depend on the machine's load; they are printed with the conditions.
"""

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)

from enm2d_ros import dds_profile  # noqa: E402
from enm2d_ros.commands import bringup  # noqa: E402

PUBLISHED = re.compile(r'published in ([0-9.]+) s')
LATENESS = re.compile(r'missed deadlines (\d+); lateness p50 ([0-9.]+) ms, p99 ([0-9.]+) ms')
RUN_TARGET_S = 5.0
FIRST_RESULT_TARGET_S = 5.0
TABLE_HEADER = 'criterion'
"""First word of the criteria table's header line (StreamingCriteria's summary table)."""


DEFAULTS_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>
  <participant profile_name="unused_not_default"><rtps/></participant>
</profiles></dds>
"""
"""A profiles file whose only profile is not a default: Fast DDS's own defaults (3 s
announcements)."""

PROBE = r"""
import sys, time
import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
qos = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
rclpy.init()
node = rclpy.create_node('discovery_probe_' + sys.argv[1])
created = time.monotonic()
if sys.argv[1] == 'pub':
    node.create_publisher(String, '/enm2d_bench/discovery', qos).publish(String(data='x'))
    while time.monotonic() - created < float(sys.argv[2]):
        rclpy.spin_once(node, timeout_sec=0.05)
else:
    sub = node.create_subscription(String, '/enm2d_bench/discovery', lambda m: None, qos)
    while sub.get_publisher_count() == 0 and time.monotonic() - created < 10.0:
        rclpy.spin_once(node, timeout_sec=0.005)
    print(time.monotonic() - created if sub.get_publisher_count() else float('nan'))
node.destroy_node()
rclpy.shutdown()
"""
"""Part 0b's two processes: ``pub HOLD_S`` (latched publisher) and ``sub`` (prints the
seconds from its node's creation to the match)."""


def profile_env(profile, defaults_file):
    """Return the environment of a run with ``profile`` (package or fastdds-defaults)."""
    env = dict(os.environ)
    env[dds_profile.PROFILE_ENV] = (dds_profile.use_package_profile({}) if profile == 'package'
                                    else defaults_file)
    return env


def discovery(repeats, late_s, defaults_file):
    """Part 0b: match time of a node started ``late_s`` after a latched publisher."""
    rows = {'package': [], 'fastdds-defaults': []}
    for _ in range(repeats):
        for profile in rows:
            env = profile_env(profile, defaults_file)
            pub = subprocess.Popen([sys.executable, '-c', PROBE, 'pub', str(late_s + 12)],
                                   env=env, stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL)
            try:
                time.sleep(late_s)
                done = subprocess.run([sys.executable, '-c', PROBE, 'sub'], env=env,
                                      capture_output=True, text=True, timeout=60)
                lines = done.stdout.strip().splitlines()
                rows[profile].append(float(lines[-1]) if lines else float('nan'))
            finally:
                pub.terminate()
                pub.wait(timeout=30)
    for profile, values in rows.items():
        print(f'  {profile:>16}: match after {" ".join(f"{v:.2f}" for v in values)} s; median '
              f'{statistics.median(values):.2f} s, max {max(values):.2f} s')


def first_result(repeats, out_root, profile='package', defaults_file=None):
    """Part 0: ``enm2d bringup --once`` as a whole command; return one row per repeat."""
    enm2d = os.path.join(os.path.dirname(sys.executable), 'enm2d')
    rows = []
    env = profile_env(profile, defaults_file)
    for index in range(repeats):
        out = os.path.join(out_root, f'first_{profile}_{index}')
        load = os.getloadavg()[0]
        before = os.times()
        start = time.perf_counter()
        table_s = None
        process = subprocess.Popen([enm2d, 'bringup', '--once', '--out', out], cwd=REPO,
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                   text=True, env=env)
        lines = []
        for line in process.stdout:
            lines.append(line)
            if table_s is None and line.startswith(TABLE_HEADER):
                table_s = time.perf_counter() - start
        code = process.wait()
        exit_s = time.perf_counter() - start
        after = os.times()
        cpu_s = (after.children_user - before.children_user
                 + after.children_system - before.children_system)
        rows.append({'profile': profile,
                     'table_s': table_s if table_s is not None else float('nan'),
                     'exit_s': exit_s, 'cpu_s': cpu_s, 'load': load, 'code': code,
                     'compiled': any('numba kernels: compiling' in line for line in lines)})
    return rows


def _print_first_result(rows):
    print(f'{"rep":>3} {"table s":>8} {"exit s":>7} {"CPU s":>6} {"load":>5} {"exit":>5}')
    for index, row in enumerate(rows):
        print(f'{index:>3} {row["table_s"]:>8.2f} {row["exit_s"]:>7.2f} {row["cpu_s"]:>6.2f} '
              f'{row["load"]:>5.2f} {row["code"]:>5}'
              + ('  (compiled the kernels: cache was cold)' if row['compiled'] else ''))
    table = statistics.median(row['table_s'] for row in rows)
    print(f'median: criteria table after {table:.2f} s (target <= {FIRST_RESULT_TARGET_S:g} s: '
          f'ratio {table / FIRST_RESULT_TARGET_S:.2f}), command ended after '
          f'{statistics.median(row["exit_s"] for row in rows):.2f} s, '
          f'{statistics.median(row["cpu_s"] for row in rows):.2f} s of CPU (command + nodes)')


def lossless_lab(repeats, out_root):
    """Part 1: bringup --once on the LAB stand-in; return rows of figures."""
    rows = []
    for index in range(repeats):
        out = os.path.join(out_root, f'lab_{index}')
        commands = bringup.node_commands(os.path.join(REPO, 'config', 'nodes'), [], True, out)
        start = time.perf_counter()
        outcome = bringup.launch(commands, out, True, 300.0)
        total = time.perf_counter() - start
        with open(outcome['logs']['enm2d_pulse_generator'], encoding='utf-8') as handle:
            match = PUBLISHED.search(handle.read())
        path = os.path.join(out, 'criteria.json')
        report = json.load(open(path, encoding='utf-8')) if os.path.exists(path) else {}
        rows.append({'run_s': float(match.group(1)) if match else float('nan'),
                     'total_s': total, 'n': report.get('n_samples'),
                     'lossless': report.get('valid') is True and report.get('n_samples') == 3001,
                     'codes': outcome['codes']})
    return rows


def realtime_runs(n_runs, rate_hz, duration_s, out_root, extra_overrides=(), priority=0):
    """Part 2: one network, n_runs paced runs triggered by a probe; return the figures."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import JointState
    from std_srvs.srv import Trigger
    from trajectory_msgs.msg import JointTrajectory

    from enm2d_ros.bags import topics
    from enm2d_ros.bags.cdr import header_stamp_ns
    from enm2d_ros.nodes import qos
    from enm2d_ros.nodes.run_protocol import RUN_TOPIC, RunAnnouncement

    out = os.path.join(out_root, 'rtf1')
    overrides = [('enm2d_pulse_generator', 'start_on_launch', 'false'),
                 ('enm2d_pulse_generator', 'real_time_factor', '1.0'),
                 ('enm2d_pulse_generator', 'sample_rate_hz', repr(rate_hz)),
                 ('enm2d_pulse_generator', 'duration_s', repr(duration_s))]
    overrides += list(extra_overrides)
    commands = bringup.node_commands(os.path.join(REPO, 'config', 'nodes'), overrides, False,
                                     out)
    processes, node = [], None
    t1_seen, js_seen, runs = {}, {}, []
    latencies = []
    try:
        # inside the try: a node refused its priority leaves none of the others running
        start_processes(commands, out, priority, processes)
        rclpy.init()
        node = rclpy.create_node('enm2d_bench_probe')
        # SingleThreadedExecutor: rclpy Jazzy's EventsExecutor fails ("SystemError: null
        # argument to internal routine") on a callback that takes the message info, which
        # the latency needs.
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        # Raw subscriptions, only the stamp read (bags/cdr.py): the probe's own load stays
        # small on a 2-core machine where it competes with the three nodes for the CPU. The
        # latency is taken from the DDS source timestamps (the system clock when the
        # generator wrote sample k and when the dynamics wrote its JointState), so it does
        # not depend on when the probe itself gets the CPU.
        node.create_subscription(
            JointTrajectory, topics.T1_MOTION_TOPIC, lambda m, info: t1_seen.setdefault(
                header_stamp_ns(m), info['source_timestamp']), qos.STREAM_QOS, raw=True)
        node.create_subscription(
            JointState, topics.JOINT_STATES_TOPIC, lambda m, info: js_seen.setdefault(
                header_stamp_ns(m), info['source_timestamp']), qos.STREAM_QOS, raw=True)
        node.create_subscription(DiagnosticArray, RUN_TOPIC,
                                 lambda m: runs.append(RunAnnouncement.from_msg(m)),
                                 qos.RUN_QOS)
        client = node.create_client(Trigger, '/enm2d_pulse_generator/start')
        deadline = time.monotonic() + 120
        while not client.service_is_ready() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        cpu_start = _cpu_seconds(processes), time.process_time(), time.monotonic()
        for _ in range(n_runs):
            t1_seen.clear()
            js_seen.clear()
            future = client.call_async(Trigger.Request())
            while not future.done():
                executor.spin_once(timeout_sec=0.01)
            run_id = int(future.result().message.split()[1])
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline and not any(
                    r and r.run_id == run_id and r.state == 'ended' for r in runs):
                executor.spin_once(timeout_sec=0.01)
            end = time.monotonic() + 0.5
            while time.monotonic() < end:
                executor.spin_once(timeout_sec=0.01)
            latencies += [js_seen[k] - t1_seen[k] for k in js_seen if k in t1_seen]
        cpu_end = _cpu_seconds(processes), time.process_time(), time.monotonic()
    finally:
        codes = stop_processes(processes, node)
    with open(os.path.join(out, 'logs', 'enm2d_pulse_generator.log'), encoding='utf-8') as fh:
        found = LATENESS.findall(fh.read())
    return {'missed': [int(m[0]) for m in found], 'lateness_p50_ms': [float(m[1]) for m in found],
            'lateness_p99_ms': [float(m[2]) for m in found],
            'latency_ms': np.asarray(latencies) * 1e-6, 'codes': codes,
            'samples_per_run': int(round(duration_s * rate_hz)) + 1,
            'cpu_percent': _cpu_percent(cpu_start, cpu_end)}


def start_processes(commands, out, priority, processes):
    """Start the node ``commands`` (logs in ``out``/logs), appending to ``processes``.

    ``priority``: SCHED_FIFO as ``enm2d bringup --realtime-priority`` (0 = normal).
    Appends as it goes, so a node refused its priority leaves the started ones stoppable.
    """
    os.makedirs(os.path.join(out, 'logs'), exist_ok=True)
    priorities = bringup.realtime_priorities(priority)
    for name, argv in commands:
        log = open(os.path.join(out, 'logs', f'{name}.log'), 'w', encoding='utf-8')
        try:
            process = bringup.start_node(argv, priorities.get(name, 0), stdout=log,
                                         stderr=subprocess.STDOUT, start_new_session=True)
        except BaseException:
            log.close()
            raise
        processes.append((name, process, log))


def stop_processes(processes, node=None):
    """Destroy the probe ``node`` and shut rclpy down, stop the processes; return codes."""
    import rclpy

    if node is not None:
        node.destroy_node()
    if rclpy.ok():
        rclpy.shutdown()
    codes = bringup._stop([(n, p, log.name) for n, p, log in processes])
    for _n, _p, log in processes:
        log.close()
    return codes


def _cpu_seconds(processes):
    """CPU time (user + system, s) of each node process so far, from /proc."""
    ticks = os.sysconf('SC_CLK_TCK')
    seconds = {}
    for name, process, _log in processes:
        with open(f'/proc/{process.pid}/stat', encoding='ascii') as handle:
            fields = handle.read().rsplit(')', 1)[1].split()
        seconds[name] = (int(fields[11]) + int(fields[12])) / ticks   # utime, stime
    return seconds


def _cpu_percent(start, end):
    """CPU use of each node and of the probe over the runs, % of one core."""
    (nodes_0, probe_0, wall_0), (nodes_1, probe_1, wall_1) = start, end
    wall = wall_1 - wall_0
    use = {name: 100.0 * (nodes_1[name] - nodes_0[name]) / wall for name in nodes_0}
    use['probe (this process)'] = 100.0 * (probe_1 - probe_0) / wall
    return use


def _print_lab(rows):
    print(f'{"rep":>3} {"run s":>7} {"samples/s":>10} {"bringup s":>10} {"lossless":>9}')
    for index, row in enumerate(rows):
        print(f'{index:>3} {row["run_s"]:>7.2f} {3001 / row["run_s"]:>10.0f} '
              f'{row["total_s"]:>10.2f} {str(row["lossless"]):>9}')
    runs = [row['run_s'] for row in rows]
    print(f'median run {statistics.median(runs):.2f} s (target <= {RUN_TARGET_S:g} s: '
          f'ratio {statistics.median(runs) / RUN_TARGET_S:.2f}); all lossless: '
          f'{all(row["lossless"] for row in rows)}')


def _print_realtime(rt, rate_hz, n_runs):
    print(f'RTF 1.0 at {rate_hz:g} Hz, {n_runs} runs of {rt["samples_per_run"]} samples in one '
          f'network: missed deadlines per run {rt["missed"]} (total {sum(rt["missed"])} of '
          f'{rt["samples_per_run"] * len(rt["missed"])})')
    if rt['lateness_p50_ms']:
        print(f'  publish lateness p50 {statistics.median(rt["lateness_p50_ms"]):.3f} ms, '
              f'p99 (worst run) {max(rt["lateness_p99_ms"]):.3f} ms')
    latency = rt['latency_ms']
    if latency.size:
        print(f'  per-step latency T1 -> JointState ({latency.size} steps): p50 '
              f'{np.percentile(latency, 50):.3f} ms, p99 {np.percentile(latency, 99):.3f} ms, '
              f'max {latency.max():.3f} ms')
    print('  CPU over the runs (% of one core, idle time between runs included): ' + ', '.join(
        f'{name} {value:.0f}' for name, value in rt['cpu_percent'].items()))
    print(f'  node exit statuses: {rt["codes"]}')


def main(argv=None):
    """Run both parts for each executor and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeats', type=int, default=3)
    parser.add_argument('--first-result-repeats', type=int, default=5,
                        help='part 0: repeats of `enm2d bringup --once` (0 = skip)')
    parser.add_argument('--discovery-repeats', type=int, default=8,
                        help='part 0b: late-node discovery repeats per profile (0 = skip)')
    parser.add_argument('--late-s', type=float, default=1.5,
                        help='part 0b: how long after the publisher the subscriber starts')
    parser.add_argument('--rt-runs', type=int, default=10)
    parser.add_argument('--rt-rates-hz', default='1000,500,250')
    parser.add_argument('--rt-duration-s', type=float, default=0.3)
    parser.add_argument('--executors', default='events,single',
                        help='ENM2D_EXECUTOR values to measure (events = the default)')
    parser.add_argument('--realtime-priority', type=int, default=0, metavar='N',
                        help='real-time part: SCHED_FIFO priorities as `enm2d bringup '
                             '--realtime-priority N` (0 = normal scheduling, the default)')
    parser.add_argument('--set', action='append', default=[], metavar='NODE:NAME:=VALUE',
                        help='parameter override for the real-time part (repeatable)')
    args = parser.parse_args(argv)
    extra = [bringup.parse_override(text) for text in args.set]
    if os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE') != 'LOCALHOST':
        print('run under tools/ros_isolated.py (LOCALHOST discovery, own domain id)')
        return 2
    out_root = tempfile.mkdtemp(prefix='enm2d_bench_network_')
    defaults_file = os.path.join(out_root, 'fastdds_defaults.xml')
    with open(defaults_file, 'w', encoding='utf-8') as handle:
        handle.write(DEFAULTS_PROFILE)
    try:
        load = os.getloadavg()
        print(f'machine: {os.cpu_count()} cores, load average {load[0]:.2f} at start '
              '(other work on the machine slows every figure)')
        if args.first_result_repeats:
            print('\n0. time to first result: `enm2d bringup --once` (LAB stand-in, 300 ms at '
                  '10 kHz, default executor), as a user runs it')
            first_result(1, os.path.join(out_root, 'warm'))  # fills the kernel cache if cold
            rows = []
            for index in range(args.first_result_repeats):     # the two profiles alternate
                for profile in ('package', 'fastdds-defaults'):
                    rows += first_result(1, os.path.join(out_root, str(index)), profile,
                                         defaults_file)
            _print_first_result([r for r in rows if r['profile'] == 'package'])
            print("  the same with Fast DDS's own discovery defaults:")
            _print_first_result([r for r in rows if r['profile'] == 'fastdds-defaults'])
        if args.discovery_repeats:
            print(f'\n0b. discovery: a node started {args.late_s:g} s after a latched '
                  'publisher, time to its match')
            discovery(args.discovery_repeats, args.late_s, defaults_file)
        for executor in args.executors.split(','):
            os.environ['ENM2D_EXECUTOR'] = executor
            print(f'\n=== executor: {executor} ===')
            if args.repeats:
                print('1. LAB stand-in, 300 ms at 10 kHz (3001 samples), RTF 0, 3 processes')
                _print_lab(lossless_lab(args.repeats, os.path.join(out_root, executor)))
            print('2. real time' + (f' (SCHED_FIFO priority {args.realtime_priority})'
                                    if args.realtime_priority else ' (normal scheduling)'))
            for rate in [float(r) for r in args.rt_rates_hz.split(',') if r]:
                rt = realtime_runs(args.rt_runs, rate, args.rt_duration_s,
                                   os.path.join(out_root, f'{executor}_{rate:g}'), extra,
                                   args.realtime_priority)
                _print_realtime(rt, rate, args.rt_runs)
    finally:
        shutil.rmtree(out_root, ignore_errors=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
