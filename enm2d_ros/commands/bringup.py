"""``enm2d bringup``: start the node network as three processes and stop it cleanly.

Starts ``enm2d_dynamics``, ``enm2d_criteria`` and ``enm2d_pulse_generator`` (in that order;
the generator waits until both report ready), each as ``python -m enm2d_ros.nodes.<module>
--ros-args --params-file config/nodes/<node>.yaml`` plus the overrides given here, each in
its own process group with its log in ``<out>/logs``. With ``--once`` every node ends after
the first run and the criteria table is printed; otherwise the network stays up (more runs
through the generator's ``~/reset`` and ``~/start`` services) until Ctrl-C. Ctrl-C (or
SIGTERM) stops every node: SIGINT, then SIGTERM, then SIGKILL, each with a timeout.

This module imports no ROS package: the nodes are separate processes.
"""

import contextlib
import json
import os
import signal
import subprocess
import sys
import time

from enm2d_ros import resources
from enm2d_ros.core.compile_notice import MARKER as COMPILE_MARKER
from enm2d_ros.core.errors import ParameterError

HELP = 'Start the ROS 2 node network (generator, dynamics, criteria) as separate processes.'

RECORDER = ('enm2d_recorder', 'enm2d_ros.nodes.recorder', 'recorder.yaml')
NODES = (  # (node name, module, params file): start order; RECORDER first with --record
    ('enm2d_dynamics', 'enm2d_ros.nodes.dynamics', 'dynamics.yaml'),
    ('enm2d_criteria', 'enm2d_ros.nodes.criteria', 'criteria.yaml'),
    ('enm2d_pulse_generator', 'enm2d_ros.nodes.pulse_generator', 'pulse_generator.yaml'),
)
ACTIVE_RESTRAINT = ('enm2d_active_head_restraint', 'enm2d_ros.nodes.active_head_restraint',
                    'active_head_restraint.yaml')
"""The loop participant ``--active-restraint`` adds (started before the generator)."""
ACTIVE_RESTRAINT_LOOP = f'{ACTIVE_RESTRAINT[0]}:restraint_pose'
STOP_STEPS_S = ((signal.SIGINT, 10.0), (signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0))

ONCE_GRACE_S = 30.0
"""With --once: the longest a node may go on after another ended cleanly. A run's nodes end
within a second of each other (the consumers are at most a flow-control window behind the
generator); one still alive 30 s later is stuck, not working (one was seen spinning for
10 min after its report was written), and is stopped and named."""


def add_restraint_arguments(parser):
    """Add --restraint, --backset-mm, --restraint-height-mm (bringup and demo)."""
    parser.add_argument('--restraint', help='head restraint file for the dynamics: a path, '
                                            'relative to config/ (restraints/x.yaml) or a '
                                            'name in config/restraints (passive_default); '
                                            'default none')
    parser.add_argument('--backset-mm', type=float, help="override the restraint's backset, mm")
    parser.add_argument('--restraint-height-mm', type=float,
                        help="override the restraint's height above the head CG, mm")
    parser.add_argument('--active-restraint', metavar='FILE',
                        help='close the loop with enm2d_active_head_restraint driving the '
                             'restraint (needs --restraint): its control-law file, a path or '
                             'relative to config/ (active_restraints/default.yaml)')


def add_arguments(parser):
    """Add the bringup options to ``parser``."""
    parser.add_argument('--params-dir', default=None,
                        help="folder of the nodes' params files (default: the package's "
                             'config/nodes)')
    parser.add_argument('--pulse', help='pulse spec for the generator (e.g. lab_standin)')
    parser.add_argument('--t1-csv', help='T1-motion CSV for the generator (instead of a pulse)')
    parser.add_argument('--t1-bag', help='a bag whose T1 motion the generator replays (instead '
                                         'of a pulse; with --duration-s 0: to its end)')
    parser.add_argument('--duration-s', type=float, help='run length, s')
    parser.add_argument('--rate-hz', type=float, help='T1 sample rate, Hz')
    parser.add_argument('--rtf', type=float, help='real-time factor (0 = as fast as possible)')
    parser.add_argument('--model', help='model file for the dynamics (e.g. models/v1b.yaml)')
    add_restraint_arguments(parser)
    parser.add_argument('--protocol', metavar='FILE',
                        help='assessment protocol the criteria rate each run by (a path, or '
                             'relative to config/: assessment/euroncap_whiplash.yaml)')
    parser.add_argument('--set', action='append', default=[], metavar='NODE:NAME:=VALUE',
                        help='any other node parameter, e.g. enm2d_dynamics:dt_max_s:=1e-4')
    parser.add_argument('--record', metavar='DIR',
                        help='also run enm2d_recorder: record every topic into a bag in DIR '
                             '(it joins the flow control, so nothing is lost)')
    parser.add_argument('--bag-name', help="with --record: the bag's name (default: by time)")
    parser.add_argument('--once', action='store_true',
                        help='run one run, print the criteria table, stop everything')
    parser.add_argument('--out', default=os.path.join('build', 'bringup'),
                        help='folder for logs and criteria.json (default build/bringup)')
    parser.add_argument('--realtime-priority', type=int, default=0, metavar='N',
                        help='run the generator on SCHED_FIFO priority N and the dynamics and '
                             'criteria on N-1 (needs CAP_SYS_NICE or RLIMIT_RTPRIO; default 0 '
                             '= normal scheduling)')
    parser.add_argument('--timeout-s', type=float, default=600.0,
                        help='with --once: stop everything after this long (default 600)')


def overrides_from_args(args):
    """Return ``[(node, name, value text)]`` for the command-line overrides."""
    pairs = []
    if args.pulse:
        pairs += [('enm2d_pulse_generator', 'source', 'pulse'),
                  ('enm2d_pulse_generator', 'pulse', args.pulse)]
    if args.t1_csv:
        pairs += [('enm2d_pulse_generator', 'source', 't1_csv'),
                  ('enm2d_pulse_generator', 't1_csv', os.path.abspath(args.t1_csv))]
    if getattr(args, 't1_bag', None):
        pairs += [('enm2d_pulse_generator', 'source', 't1_bag'),
                  ('enm2d_pulse_generator', 't1_bag', os.path.abspath(args.t1_bag))]
    for option, name in (('duration_s', 'duration_s'), ('rate_hz', 'sample_rate_hz'),
                         ('rtf', 'real_time_factor')):
        value = getattr(args, option)
        if value is not None:
            pairs.append(('enm2d_pulse_generator', name, repr(float(value))))
    if args.model:
        pairs.append(('enm2d_dynamics', 'model_file', args.model))
    if getattr(args, 'restraint', None):
        text = args.restraint
        pairs += [('enm2d_dynamics', 'restraint_file',
                   os.path.abspath(text) if os.path.isfile(text) else text),
                  # the criteria join the contact wrench and end NIC at the end of contact
                  ('enm2d_criteria', 'head_restraint', 'true')]
    if getattr(args, 'protocol', None):
        text = args.protocol
        pairs.append(('enm2d_criteria', 'protocol_file',
                      os.path.abspath(text) if os.path.isfile(text) else text))
    for option, name in (('backset_mm', 'backset_mm'),
                         ('restraint_height_mm', 'restraint_height_mm')):
        value = getattr(args, option, None)
        if value is not None:
            pairs.append(('enm2d_dynamics', name, f"'{float(value)!r}'"))
    if getattr(args, 'active_restraint', None):
        if not getattr(args, 'restraint', None):
            raise ParameterError('--active-restraint needs --restraint (the restraint it moves)')
        text = args.active_restraint
        pairs += [(ACTIVE_RESTRAINT[0], 'active_restraint_file',
                   os.path.abspath(text) if os.path.isfile(text) else text),
                  ('enm2d_pulse_generator', 'loop.participants',
                   f"['{ACTIVE_RESTRAINT_LOOP}']")]
    if getattr(args, 'record', None):
        consumers = [name for name, _m, _f in NODES if name != 'enm2d_pulse_generator']
        pairs += [('enm2d_recorder', 'output_dir', os.path.abspath(args.record)),
                  ('enm2d_pulse_generator', 'flow_control.consumers',
                   '[' + ','.join(consumers + [RECORDER[0]]) + ']'),
                  # the criteria and the recorder both subscribe to the dynamics' outputs
                  ('enm2d_dynamics', 'ready_subscribers', '2')]
        if getattr(args, 'bag_name', None):
            pairs.append(('enm2d_recorder', 'bag_name', args.bag_name))
    pairs += [parse_override(item) for item in args.set]
    return pairs


def parse_override(item):
    """Return ``(node, name, value text)`` for one ``NODE:NAME:=VALUE`` override."""
    node, sep, rest = item.partition(':')
    name, sep2, value = rest.partition(':=')
    if not (sep and sep2 and node and name):
        raise ParameterError(f'--set {item!r}: expected NODE:NAME:=VALUE')
    return node, name, value


def node_commands(params_dir, overrides, once, out_dir, record=False, active=False):
    """Return ``[(node name, argv)]`` for the nodes (the recorder first when ``record``).

    ``active``: with the active head restraint (before the generator, which waits for it).
    """
    nodes = ((RECORDER,) if record else ()) + NODES[:-1] + (
        (ACTIVE_RESTRAINT,) if active else ()) + NODES[-1:]
    known = {name for name, _m, _f in nodes}
    for node, name, _value in overrides:
        if node not in known:
            raise ParameterError(f'unknown node {node!r} in a parameter override '
                                 f'({node}:{name}); nodes: {sorted(known)}')
    commands = []
    for node, module, params_file in nodes:
        path = os.path.join(params_dir, params_file)
        if not os.path.isfile(path):
            raise ParameterError(f'params file {path} not found')
        argv = [sys.executable, '-m', module, '--ros-args', '--params-file', path]
        extra = [(name, value) for n, name, value in overrides if n == node]
        if once:
            extra.append(('exit_after_run', 'true'))
        if node == 'enm2d_criteria':
            extra.append(('output_json', os.path.abspath(os.path.join(out_dir,
                                                                       'criteria.json'))))
        for name, value in extra:
            # node-qualified: beats the node's own entry in the params file
            argv += ['-p', f'{node}:{name}:={value}']
        commands.append((node, argv))
    return commands


def _stop(processes):
    """Stop every process group (SIGINT, SIGTERM, SIGKILL); return their exit codes."""
    for sig, timeout_s in STOP_STEPS_S:
        alive = [p for _n, p, _l in processes if p.poll() is None]
        if not alive:
            break
        for process in alive:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(process.pid, sig)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and any(p.poll() is None for p in alive):
            time.sleep(0.05)
    return {name: process.poll() for name, process, _log in processes}


def _environment():
    env = dict(os.environ)
    if env.get('ROS_AUTOMATIC_DISCOVERY_RANGE') != 'LOCALHOST':
        print('enm2d bringup: ROS_AUTOMATIC_DISCOVERY_RANGE set to LOCALHOST for the nodes '
              '(DDS traffic stays on this machine)', file=sys.stderr)
        env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.setdefault('PYTHONUNBUFFERED', '1')
    return env


REALTIME_NODES = ('enm2d_pulse_generator', 'enm2d_dynamics', 'enm2d_criteria',
                  ACTIVE_RESTRAINT[0])
"""The nodes ``--realtime-priority`` puts on SCHED_FIFO (the generator one level above the
other two: it keeps the clock; the recorder stays a normal process)."""


def realtime_priorities(priority):
    """Return ``{node: SCHED_FIFO priority}`` for ``--realtime-priority`` (0: none)."""
    if not priority:
        return {}
    high = os.sched_get_priority_max(os.SCHED_FIFO)
    if not 2 <= priority <= high:
        raise ParameterError(f'--realtime-priority {priority}: expected 2 to {high} '
                             '(0 = off)')
    return {name: priority if name == 'enm2d_pulse_generator' else priority - 1
            for name in REALTIME_NODES}


def start_node(argv, priority=0, **popen_args):
    """Start one node process, on SCHED_FIFO at ``priority`` when it is > 0.

    The policy is set in the child before it runs the node, so every thread of the node
    (the executor's, DDS's) inherits it. Raises ParameterError, naming what is missing,
    when the system refuses it (it needs CAP_SYS_NICE, e.g. root, or an RLIMIT_RTPRIO of at
    least ``priority``: ``rtprio`` in /etc/security/limits.conf).
    """
    if priority:
        popen_args['preexec_fn'] = lambda: os.sched_setscheduler(
            0, os.SCHED_FIFO, os.sched_param(priority))
    try:
        return subprocess.Popen(argv, **popen_args)
    except subprocess.SubprocessError as error:
        raise ParameterError(f'cannot run {argv[2] if len(argv) > 2 else argv[0]} on SCHED_FIFO '
                             f'priority {priority} ({error}): this needs CAP_SYS_NICE (e.g. '
                             'root) or an RLIMIT_RTPRIO of at least that (rtprio in '
                             '/etc/security/limits.conf)') from None


class LogEcho:
    """Echo the node log lines that hold ``marker`` (the compile notices) on ``stream``.

    A first run with an empty kernel cache compiles for tens of seconds inside the nodes,
    whose output goes to their logs; without this the terminal shows nothing meanwhile.
    """

    def __init__(self, marker=COMPILE_MARKER, stream=None):
        self.marker = marker
        self.stream = stream
        self._offsets = {}
        self._partial = {}

    def poll(self, logs):
        """Echo the new complete lines of ``logs`` ({node: path}) that hold the marker."""
        for name, path in logs.items():
            try:
                with open(path, 'rb') as handle:
                    handle.seek(self._offsets.get(name, 0))
                    data = handle.read()
            except OSError:
                continue
            self._offsets[name] = self._offsets.get(name, 0) + len(data)
            text = self._partial.pop(name, b'') + data
            *lines, rest = text.split(b'\n')
            if rest:
                self._partial[name] = rest
            for line in lines:
                line = line.decode('utf-8', errors='replace')
                if self.marker in line:
                    message = line[line.index(self.marker):]
                    print(f'enm2d bringup: {name}: {message}',
                          file=self.stream or sys.stderr, flush=True)


def launch(commands, out_dir, once, timeout_s, priorities=None, on_poll=None):
    """Start the nodes, wait (for the end of the run with ``once``), stop all of them.

    ``priorities`` maps node names to a SCHED_FIFO priority (:func:`realtime_priorities`);
    ``on_poll`` (no arguments) is called every 50 ms while the nodes run.

    Returns
    -------
    dict
        'codes' (node -> exit status), 'interrupted', 'timed_out', 'stuck' (nodes still
        running ONCE_GRACE_S after another ended, with ``once``; stopped), 'wall_s', 'logs'.
    """
    log_dir = os.path.join(out_dir, 'logs')
    os.makedirs(log_dir, exist_ok=True)
    env = _environment()
    processes = []
    interrupted = timed_out = False
    stuck = []
    first_end = None
    previous = signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(
        KeyboardInterrupt()))
    start = time.monotonic()
    echo = LogEcho()
    try:
        for name, argv in commands:
            log_path = os.path.join(log_dir, f'{name}.log')
            with open(log_path, 'w', encoding='utf-8') as log:
                process = start_node(argv, (priorities or {}).get(name, 0), env=env,
                                     stdout=log, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL, start_new_session=True)
            processes.append((name, process, log_path))
        while True:
            echo.poll({name: log for name, _p, log in processes})
            if on_poll is not None:
                on_poll()
            codes = [p.poll() for _n, p, _l in processes]
            if once and all(code is not None for code in codes):
                break
            if any(code not in (None, 0) for code in codes):
                break      # a node failed: stop the others
            if once and time.monotonic() - start > timeout_s:
                timed_out = True
                break
            if once and first_end is None and 0 in codes:
                first_end = time.monotonic()
            if once and first_end is not None and time.monotonic() - first_end > ONCE_GRACE_S:
                stuck = [name for (name, _p, _l), code in zip(processes, codes) if code is None]
                break
            time.sleep(0.05)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        codes = _stop(processes)
        echo.poll({name: log for name, _p, log in processes})
        signal.signal(signal.SIGTERM, previous)
    return {'codes': codes, 'interrupted': interrupted, 'timed_out': timed_out, 'stuck': stuck,
            'wall_s': time.monotonic() - start,
            'logs': {name: log for name, _p, log in processes}}


def _tail(path, lines=15):
    with open(path, encoding='utf-8', errors='replace') as handle:
        return ''.join(handle.readlines()[-lines:])


def run_network(args, on_poll=None):
    """Run the network as ``args`` says; return (exit status, outcome, criteria or None).

    ``on_poll``: as in :func:`launch`.
    """
    params_dir = args.params_dir or resources.config_path('nodes')
    out_dir = args.out
    os.makedirs(out_dir, exist_ok=True)
    json_path = os.path.join(out_dir, 'criteria.json')
    if os.path.exists(json_path):
        os.remove(json_path)
    commands = node_commands(params_dir, overrides_from_args(args), args.once, out_dir,
                             record=bool(getattr(args, 'record', None)),
                             active=bool(getattr(args, 'active_restraint', None)))
    priorities = realtime_priorities(getattr(args, 'realtime_priority', 0))
    outcome = launch(commands, out_dir, args.once, args.timeout_s, priorities, on_poll)
    failed = {name: code for name, code in outcome['codes'].items() if code not in (0, None)}
    criteria = None
    if os.path.exists(json_path):
        with open(json_path, encoding='utf-8') as handle:
            criteria = json.load(handle)
    for name in outcome['stuck']:
        print(f'enm2d bringup: {name} was still running {ONCE_GRACE_S:g} s after another node '
              'had ended its run; stopped (exit status '
              f'{outcome["codes"][name]})', file=sys.stderr)
    if failed or outcome['timed_out']:
        for name, code in failed.items():
            print(f'enm2d bringup: {name} exited with status {code}; its log ends:\n'
                  + _tail(outcome['logs'][name]), file=sys.stderr)
        if outcome['timed_out']:
            print(f'enm2d bringup: the run did not end within {args.timeout_s:g} s; '
                  'stopped every node', file=sys.stderr)
        return 1, outcome, criteria
    if args.once and criteria is None:
        print('enm2d bringup: the criteria node wrote no report; its log ends:\n'
              + _tail(outcome['logs']['enm2d_criteria']), file=sys.stderr)
        return 1, outcome, criteria
    return (130 if outcome['interrupted'] else 0), outcome, criteria


class TableWatch:
    """Print the criteria table as soon as the criteria node has written its report.

    The node writes the report whole and renames it into place; the three processes then
    take a second or more to shut down, and the table is the result the user waits for.
    """

    def __init__(self, json_path):
        self.json_path = json_path
        self.shown = False

    def poll(self):
        """Print the table once, if the report exists."""
        if self.shown or not os.path.exists(self.json_path):
            return
        try:
            with open(self.json_path, encoding='utf-8') as handle:
                report = json.load(handle)
        except (OSError, ValueError):
            return      # read again at the next poll (or after the nodes ended)
        self.show(report)

    def show(self, report):
        """Print the table of ``report`` unless it was printed already."""
        if not self.shown and report is not None and 'summary_table' in report:
            print(report['summary_table'], flush=True)
            if 'rating_table' in report:
                print(report['rating_table'], flush=True)
            self.shown = True


def run(args):
    """Run ``enm2d bringup``; return the exit status."""
    watch = TableWatch(os.path.join(args.out, 'criteria.json'))
    status, outcome, criteria = run_network(args, watch.poll if args.once else None)
    watch.show(criteria)
    print(f'enm2d bringup: {len(outcome["codes"])} nodes stopped after '
          f'{outcome["wall_s"]:.2f} s; exit statuses {outcome["codes"]}; logs in '
          f'{os.path.join(args.out, "logs")}')
    if criteria is not None and not criteria.get('valid', False):
        print('enm2d bringup: the run was not clean: ' + '; '.join(criteria.get('problems', [])
                                                                  or [criteria.get('error', '')]))
        return status or 1
    return status
