"""ROS 2 node ``enm2d_pulse_generator``: publishes the T1 motion of a run, sample by sample.

Publishes ``/enm2d/t1_motion`` (trajectory_msgs/JointTrajectory: joints t1_x, t1_z,
t1_pitch; one point with positions, velocities, accelerations; header stamp = sample time),
``/enm2d/run`` (run announcements, nodes/run_protocol.py), ``/diagnostics`` and, when
``publish_clock`` is set, ``/clock``. Subscribes ``/enm2d/progress`` (flow control,
nodes/flow_control.py). Services ``~/start`` and ``~/reset`` (std_srvs/Trigger). The run
protocol's source side (announcements, readiness, stalls, consumers' failures) is
nodes/run_source.py, shared with the player; this node holds the samples and the pacing.

At ``real_time_factor`` 0 it publishes as fast as the slowest consumer handles samples,
never more than ``flow_control.window`` ahead of it: nothing is dropped. At a factor r > 0
sample k is due at wall time start + (t_k - t_0) / r; one published more than a sample
period (/ r) after it was due counts as a missed deadline.
"""

import gc
import math
import sys
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from enm2d_ros.bags import topics
from enm2d_ros.core.conventions import NS_PER_S
from enm2d_ros.core.errors import Enm2dError, ParameterError
from enm2d_ros.core.pulses import make_pulse, parse_pulse_spec
from enm2d_ros.core.seat.motion import pulse_t1_motion
from enm2d_ros.core.t1_motion import SampledT1Motion, TabulatedT1Motion
from enm2d_ros.nodes import conversions, loop_protocol, qos
from enm2d_ros.nodes.params import ParamSpec, current, declare_parameters
from enm2d_ros.nodes.run_protocol import RunAnnouncement
from enm2d_ros.nodes.run_source import RunSource
from enm2d_ros.nodes.spinning import run_node

NODE_NAME = 'enm2d_pulse_generator'
T1_TOPIC = topics.T1_MOTION_TOPIC
DEFAULT_CONSUMERS = ('enm2d_dynamics', 'enm2d_criteria')
PACED_SPIN_S = 0.01
"""Spin timeout while a paced run publishes (the pace timer wakes the executor)."""

ACK_WAIT_S = 0.005
"""Longest spin while no credit is left (an acknowledgement ends the wait at once)."""

PARAMS = (
    ParamSpec('source', 'pulse', 'where the T1 motion comes from: a pulse of the library '
              '(parameter pulse; a pulse CSV is the pulse spec csv:path=...), a T1-motion '
              'CSV (parameter t1_csv), the T1 motion of a bag (parameter t1_bag) or the '
              'seat model (parameter seat_model) driven by the pulse',
              choices=('pulse', 't1_csv', 't1_bag', 'seat_model')),
    ParamSpec('seat_model', '', 'seat file (config/seats/*.yaml, docs/seat.md) when '
              'source=seat_model: T1 x, z and pitch of the torso in the seat under the pulse'),
    ParamSpec('pulse', 'lab_standin', 'pulse spec (core.pulses grammar), e.g. lab_standin, '
              'half_sine:peak_g=12,delta_v_kmh=10'),
    ParamSpec('t1_csv', '', 'T1-motion CSV file (core.t1_motion format) when source=t1_csv'),
    ParamSpec('t1_csv_subtract_initial', False, 'subtract the first row of the T1 CSV '
              '(file with absolute positions)'),
    ParamSpec('t1_bag', '', 'bag (directory or .mcap) whose T1 motion is replayed when '
              'source=t1_bag; exact at its stamps, quintic Hermite between them'),
    ParamSpec('t1_bag_topic', topics.T1_MOTION_TOPIC, 'JointTrajectory topic of the T1 motion '
              'in t1_bag'),
    ParamSpec('sample_rate_hz', 10000.0, 'T1 sample rate', 'Hz', 1.0, 100000.0),
    ParamSpec('duration_s', 0.3, 'run length from the first sample (0: to the end of a '
              'bounded source)', 's', 0.0, 60.0),
    ParamSpec('start_time_s', 0.0, 'time of the first sample', 's', 0.0, 60.0),
    ParamSpec('real_time_factor', 0.0, 'simulated seconds per wall-clock second; 0 = as fast '
              'as the consumers go, lossless', '', 0.0, 100.0),
    ParamSpec('start_on_launch', True, 'start a run at launch (else on ~/start)'),
    ParamSpec('exit_after_run', False, 'end the process after the first run has ended'),
    ParamSpec('publish_clock', False, 'publish /clock with each sample time'),
    ParamSpec('flow_control.consumers', DEFAULT_CONSUMERS, 'nodes whose progress gates the '
              'stream (empty: no gating, paced runs only)'),
    ParamSpec('loop.participants', ('',), "loop participants of every run, entries "
              "'<node>:<input>[+<input>]' with inputs head_wrench, restraint_pose "
              "(nodes/loop_protocol.py; [''] = none, an open-loop run); they join the flow "
              'control'),
    ParamSpec('flow_control.window', 64, 'most samples in flight beyond the slowest '
              'consumer', 'samples', 1, qos.FLOW_WINDOW_MAX),
    ParamSpec('flow_control.stall_timeout_s', 20.0, 'abort the run when no consumer '
              'progress arrives for this long while samples are pending', 's', 0.1, 3600.0),
    ParamSpec('ready_timeout_s', 120.0, 'abort a run whose consumers have not all reported '
              'ready after this long', 's', 0.1, 3600.0),
    ParamSpec('diagnostics_period_s', 0.5, '/diagnostics period', 's', 0.05, 60.0),
)


def _participants(values):
    """Return ``{input: node}`` of parameter loop.participants (ParameterError if bad)."""
    return loop_protocol.parse_participants(values['loop.participants'])


def _consumers(values):
    """Return the flow-control consumers ('' entries dropped: `-p x:=['']` means none).

    The loop participants are consumers too (nodes/loop_protocol.py), after the others.
    """
    named = tuple(name for name in values['flow_control.consumers'] if name)
    extra = tuple(name for name in loop_protocol.participant_nodes(_participants(values))
                  if name not in named)
    return named + extra


def _check_combination(values):
    """Refuse parameter combinations that cannot work together."""
    try:
        _participants(values)
    except ParameterError as error:
        return str(error)
    if values['source'] == 't1_csv' and not values['t1_csv']:
        return 'source=t1_csv needs the parameter t1_csv (a file path)'
    if values['source'] == 'seat_model' and not values['seat_model']:
        return 'source=seat_model needs the parameter seat_model (a seat file)'
    if values['source'] == 'seat_model' and values['duration_s'] == 0.0:
        return 'source=seat_model needs duration_s > 0 (the torso is integrated that far)'
    if values['source'] == 't1_bag' and not values['t1_bag']:
        return 'source=t1_bag needs the parameter t1_bag (a bag directory or .mcap file)'
    if values['real_time_factor'] == 0.0 and not _consumers(values):
        return ('real_time_factor 0 (as fast as possible) needs flow_control.consumers: '
                'without acknowledgements samples would be lost')
    return None


def build_motion(values):
    """Return the T1Motion the parameters describe (raises an Enm2dError if they are bad)."""
    if values['source'] in ('pulse', 'seat_model'):
        return pulse_t1_motion(make_pulse(parse_pulse_spec(values['pulse'])),
                               values['seat_model'] if values['source'] == 'seat_model' else None,
                               values['start_time_s'] + values['duration_s'])
    if values['source'] == 't1_bag':
        # imported here: the bag readers (rosbags, mcap) cost every start 0.3 s of CPU
        from enm2d_ros.bags.convert import t1_samples_from_bag

        path = values['t1_bag']
        samples = t1_samples_from_bag(path, values['t1_bag_topic'])
        return SampledT1Motion(samples, source=f'T1 motion of bag {path} '
                                               f'({values["t1_bag_topic"]})')
    return TabulatedT1Motion.from_csv(values['t1_csv'],
                                      subtract_initial=values['t1_csv_subtract_initial'])


def sample_grid_ns(start_s, duration_s, rate_hz):
    """Return the sample stamps (int ns): start, start + 1/rate, ..., start + duration."""
    n_steps = int(round(duration_s * rate_hz))
    if n_steps < 1:
        raise ParameterError(f'duration_s {duration_s} s holds no sample period at '
                             f'{rate_hz} Hz')
    start_ns = conversions.s_to_ns(start_s)
    steps = np.arange(n_steps + 1, dtype=np.int64)
    return start_ns + np.rint(steps * (NS_PER_S / rate_hz)).astype(np.int64)


class _Run:
    """One run's samples and bookkeeping."""

    def __init__(self, run_id, motion, stamps_ns, rtf):
        self.run_id = run_id
        self.motion_text = motion.describe()
        self.stamps_ns = stamps_ns
        samples = motion.sample(stamps_ns / NS_PER_S)
        self.pos, self.vel, self.acc = samples.pos, samples.vel, samples.acc
        self.next = 0
        self.rtf = rtf
        self.state = 'waiting'
        self.start_wall = None
        self.lateness_s = []
        self.missed = 0
        period_s = (stamps_ns[1] - stamps_ns[0]) / NS_PER_S if len(stamps_ns) > 1 else 0.0
        self.period_ns = int(stamps_ns[1] - stamps_ns[0]) if len(stamps_ns) > 1 else 0
        self.deadline_slack_s = period_s / rtf if rtf > 0 else math.inf

    @property
    def n(self):
        return len(self.stamps_ns)

    def due_wall(self, index):
        return self.start_wall + (self.stamps_ns[index] - self.stamps_ns[0]) / NS_PER_S / self.rtf


class PulseGenerator(Node):
    """Publishes T1 motion runs with flow control and pacing (module docstring)."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.values = declare_parameters(self, PARAMS, extra_check=_check_combination)
        self.t1_pub = self.create_publisher(JointTrajectory, T1_TOPIC, qos.STREAM_QOS,
                                            event_callbacks=qos.STREAM_PUB_EVENTS)
        self.source = RunSource(self, self.abort_run)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics',
                                              qos.DIAGNOSTICS_QOS)
        self.clock_pub = self.create_publisher(Clock, '/clock', qos.CLOCK_QOS)
        self.create_service(Trigger, '~/start', self._on_start)
        self.create_service(Trigger, '~/reset', self._on_reset)
        self.run = None
        self.run_id = 0
        self.runs_ended = 0
        self.done = False
        self.last_error = ''
        self.pace_timer = None
        self.create_timer(self.values['diagnostics_period_s'], self._publish_diagnostics)
        if self.values['start_on_launch']:
            ok, message = self.start_run()
            if not ok:
                raise ParameterError(message)

    # ---------------------------------------------------------------- lifecycle

    def start_run(self):
        """Begin a new run with the current parameters; return (ok, message)."""
        if self.run is not None:
            return False, f'run {self.run.run_id} is {self.run.state}; reset it first'
        values = current(self, PARAMS)
        try:
            motion = build_motion(values)
            duration = values['duration_s']
            if duration == 0.0:
                if motion.end_s is None:
                    raise ParameterError('duration_s = 0 needs a bounded source; '
                                         f'{motion.describe()} is unbounded')
                duration = motion.end_s - values['start_time_s']
            stamps = sample_grid_ns(values['start_time_s'], duration,
                                    values['sample_rate_hz'])
            self.run_id += 1
            run = _Run(self.run_id, motion, stamps, values['real_time_factor'])
        except Enm2dError as error:
            self.last_error = str(error)
            self.get_logger().error(f'cannot start a run: {error}')
            return False, str(error)
        self.values = values        # the parameters this run uses
        self.publish_clock = values['publish_clock']
        self.run = run
        self.source.begin(
            RunAnnouncement(
                run_id=run.run_id, state='running', n_planned=run.n, published=0,
                period_ns=run.period_ns, t0_ns=int(run.stamps_ns[0]), source=run.motion_text,
                participants=loop_protocol.participants_text(_participants(values)),
                real_time_factor=run.rtf),
            _consumers(values), values['flow_control.window'],
            values['flow_control.stall_timeout_s'], values['ready_timeout_s'])
        self.get_logger().info(
            f'run {run.run_id}: {run.n} samples at {values["sample_rate_hz"]:g} Hz, '
            f'{duration:g} s of {run.motion_text}; real-time factor '
            f'{values["real_time_factor"]:g}; waiting for {list(self.source.window.consumers)}')
        return True, f'run {run.run_id} started'

    def abort_run(self, reason):
        """End the current run early, announcing why."""
        if self.run is None:
            return
        self.last_error = reason
        self._stop_pacing()
        self.get_logger().error(f'run {self.run.run_id} aborted at sample '
                                f'{self.run.next}/{self.run.n}: {reason}')
        self._announce('aborted', reason)
        self.run = None

    def _finish_run(self):
        run = self.run
        self._announce('ended')
        wall = time.monotonic() - run.start_wall
        text = (f'run {run.run_id} ended: {run.n} samples published in {wall:.3f} s '
                f'({run.n / wall:.0f} samples/s; process CPU {time.process_time():.2f} s)')
        if run.rtf > 0:
            late = np.asarray(run.lateness_s) * 1e3
            text += (f'; missed deadlines {run.missed}; lateness p50 '
                     f'{np.percentile(late, 50):.3f} ms, p99 {np.percentile(late, 99):.3f} ms')
        self.get_logger().info(text)
        self.last_summary = text
        self.runs_ended += 1
        self.run = None
        if self.values['exit_after_run']:
            # The 'ended' announcement must reach the consumers before this process goes.
            self.source.run_pub.wait_for_all_acked(Duration(seconds=5.0))
            self.done = True

    def _announce(self, state, reason=''):
        run = self.run
        self.source.end(state, int(run.stamps_ns[min(run.next, run.n - 1)]), reason)

    # ---------------------------------------------------------------- the main loop

    def step(self):
        """Publish what flow control and pacing allow now; return the spin timeout, s."""
        run = self.run
        if run is None:
            return 0.05
        now = time.monotonic()
        if run.state == 'waiting':
            if not self.source.wait_ready(now, self.t1_pub.get_subscription_count(), T1_TOPIC):
                return 0.01
            run.state = 'publishing'
            run.start_wall = time.monotonic()
            if run.rtf > 0:
                # Paced: a timer at the sample period publishes what is due. The loop then
                # spins with one constant timeout (rclpy rebuilds its wait set whenever the
                # timeout changes, which costs more than a sample at 1 kHz).
                period_s = run.period_ns / NS_PER_S / run.rtf
                # No cyclic garbage collection while paced: a full collection pauses the
                # process for milliseconds, a missed deadline at 1 kHz. The run allocates
                # no reference cycles; collection resumes (and runs) when pacing stops.
                gc.disable()
                self.pace_timer = self.create_timer(period_s, self._on_pace)
                self._on_pace()     # sample 0 is due now
        if run.state == 'publishing':
            if run.rtf > 0:
                if self.source.window.credit() == 0:
                    self.source.check_stall(now)
                return PACED_SPIN_S
            return self._publish_some(run, now)
        if self.source.window.all_handled():
            self._finish_run()
            return 0.0
        self.source.check_stall(now)
        return ACK_WAIT_S

    def _publish_some(self, run, now):
        credit = self.source.window.credit()
        published = 0
        while credit > 0 and run.next < run.n:
            if run.rtf > 0:
                due = run.due_wall(run.next)
                now = time.monotonic()
                if now < due:
                    break
                lateness = now - due
                run.lateness_s.append(lateness)
                if lateness > run.deadline_slack_s:
                    run.missed += 1
            self._publish_sample(run, run.next)
            run.next += 1
            credit -= 1
            published += 1
            if published >= 64:
                break
        if run.next >= run.n:
            run.state = 'draining'
            return 0.0
        if run.rtf > 0 and credit > 0:
            wait = run.due_wall(run.next) - time.monotonic()
            return 0.0 if wait < 0.0003 else min(wait - 0.0002, 0.05)
        if credit == 0:
            # wait for an acknowledgement: spin_once returns as soon as one is handled
            self.source.check_stall(now)
            return ACK_WAIT_S
        return 0.0

    def _on_pace(self):
        run = self.run
        if run is None or run.state != 'publishing':
            self._stop_pacing()
            return
        self._publish_some(run, time.monotonic())
        if run.state != 'publishing':
            self._stop_pacing()

    def _stop_pacing(self):
        if self.pace_timer is not None:
            self.destroy_timer(self.pace_timer)
            self.pace_timer = None
            gc.enable()
            gc.collect()

    def _publish_sample(self, run, index):
        stamp_ns = int(run.stamps_ns[index])
        # serialized directly: the message t1_sample_to_msg builds (conversions.py)
        self.t1_pub.publish(conversions.t1_sample_bytes(
            stamp_ns, run.pos[index], run.vel[index], run.acc[index]))
        self.source.window.on_published()
        if self.publish_clock:
            self.clock_pub.publish(conversions.clock_bytes(stamp_ns))

    # ---------------------------------------------------------------- callbacks

    def _on_start(self, request, response):
        response.success, response.message = self.start_run()
        return response

    def _on_reset(self, request, response):
        if self.run is not None:
            self.abort_run('reset service called')
            response.message = 'run aborted; ready for ~/start'
        else:
            response.message = 'no run active; ready for ~/start'
        response.success = True
        return response

    def _publish_diagnostics(self):
        run = self.run
        values = {'run_id': self.run_id, 'runs_ended': self.runs_ended,
                  'state': 'idle' if run is None else run.state, 'last_error': self.last_error}
        level = 'ERROR' if self.last_error else 'OK'
        if run is not None:
            values.update({'published': run.next, 'planned': run.n,
                           'missed_deadlines': run.missed})
            values.update(self.source.diagnostics())
            if run.missed:
                level = 'WARN' if level == 'OK' else level
        status = conversions.diagnostic_status(
            f'{NODE_NAME}: run', level, self.last_error or values['state'], values)
        self.diag_pub.publish(conversions.diagnostic_array(
            self.get_clock().now().nanoseconds, [status]))


def main(args=None):
    """Run the pulse generator node until Ctrl-C (or the end of a run with exit_after_run)."""
    return run_node(PulseGenerator, args, 'step')


if __name__ == '__main__':
    sys.exit(main())
