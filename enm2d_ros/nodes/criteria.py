"""ROS 2 node ``enm2d_criteria``: injury criteria of a run, while it runs and at its end.

Subscribes ``/enm2d/upper_neck_wrench`` and ``/enm2d/head_accel`` (HIC, Nkm, Nij),
``/enm2d/oc_accel`` and ``/enm2d/t1_motion`` (NIC: OC and T1 x accelerations),
``/enm2d/head_restraint_wrench`` (head-restraint contact, used with ``head_restraint`` true),
``/enm2d/run`` and ``/enm2d/progress`` (the dynamics' failure, on its progress report: the
run protocol, nodes/run_consumer.py). The streams are joined
by stamp; each complete sample goes to :class:`core.criteria.StreamingCriteria` in time
order.

Publishes ``/enm2d/criteria`` (DiagnosticArray: one status per criterion with its value,
times and the threshold table's level, plus a summary status; ``phase`` = running or
final; at the end, with ``head_restraint`` true or a ``protocol_file``, also ``rear_impact``
and, with a protocol file, ``rating``), ``/enm2d/criteria/hic36`` and
``/enm2d/criteria/nkm_max`` (std_msgs/Float64),
``/diagnostics`` and its flow-control progress. At the end of a run it logs a summary table
and, when ``output_json`` is set, writes the final report there. The final values are
``StreamingCriteria.finalize()``: equal to ``evaluate_criteria`` on the same samples.

The streams are taken as bytes and read without message classes (T1 by
nodes/t1_gate.py, the others by conversions.stamped_six_from_bytes, which hands anything
unusual to rclpy's decoder; a message that does not decode is reported and ignored), and
the messages queued behind the one that woke the node are taken in the same callback
(nodes/draining.py).

T1 samples pass the same gate as in the dynamics node (nodes/run_protocol.py), so both
nodes accept and reject alike: a rejected sample is handled at once, an accepted one when
the dynamics' outputs for it have arrived (or the dynamics reported a failure).

Head restraint (parameter ``head_restraint``, read at a run's start like every parameter).
Whether the dynamics has a restraint is its own parameter, applied at its own run start,
and it creates its ``/enm2d/head_restraint_wrench`` publisher either way: nothing this node
receives says so before a run's samples, so guessing ('auto') would race. The rule is
therefore this node's parameter (``enm2d bringup --restraint`` sets both nodes). With
true the contact wrench is a fifth part of every sample in the lossless join above (a
sample is complete, handled and acknowledged only when it has arrived too; ready only
with a publisher on it); a sample is in contact while the force is not zero, the rule of
the core's ``contact_active`` (``rear_impact.contact_from_force``). At the end of the run the
NIC window ends at the end of the first contact phase (the ``nic`` status and the
``rear_impact`` status, ``StreamingCriteria.finalize_rear_impact`` = ``evaluate_rear_impact``
of the same samples); a run without contact keeps ``nic_window_s``. True without any
contact message makes the run's criteria NOT VALID, naming it; false while contact
messages arrive is a WARN (they are ignored). The running values keep the fixed window.

Rating (parameter ``protocol_file``, ``protocol_test``): at the end of a run the seat-test
criteria are rated by the protocol file as ``enm2d assess`` rates a run (one code,
core/criteria/rating.py): the ``rating`` status carries the per-criterion values, limits
and fractions, the test's score, the total, the gaps of an incomplete rating and the text
table ``enm2d assess`` prints, which is also logged. A bad protocol file is refused when
set, naming the parameter, the file and the key. The head velocity is not on any topic, so
over ROS the rebound velocity has no value (the rating names it as not scored).
"""

import dataclasses
import json
import os
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import AccelStamped, WrenchStamped
from rclpy.duration import Duration
from rclpy.node import Node
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory

from enm2d_ros.bags import topics
from enm2d_ros.core.compile_notice import compile_notice
from enm2d_ros.core.criteria import CriteriaConfig, StreamingCriteria, load_thresholds
from enm2d_ros.core.criteria.rear_impact import contact_from_force
from enm2d_ros.core.criteria.streaming import warm_up as warm_up_criteria
from enm2d_ros.core.errors import Enm2dError, InputDataError
from enm2d_ros.nodes import conversions, draining, qos
from enm2d_ros.nodes import criteria_assessment as assessment
from enm2d_ros.nodes.names import DYNAMICS_NODE_NAME, DYNAMICS_TOPICS
from enm2d_ros.nodes.params import ParamSpec, current, declare_parameters
from enm2d_ros.nodes.run_consumer import RunConsumer
from enm2d_ros.nodes.spinning import run_node
from enm2d_ros.nodes.status_notes import StatusNotes
from enm2d_ros.nodes.t1_gate import RawSampleGate

NODE_NAME = 'enm2d_criteria'
CRITERIA_TOPIC = topics.CRITERIA_TOPIC
HIC36_TOPIC = topics.HIC36_TOPIC
NKM_TOPIC = topics.NKM_MAX_TOPIC
T1_TOPIC = topics.T1_MOTION_TOPIC
RESTRAINT_TOPIC = DYNAMICS_TOPICS['head_restraint_wrench']
PARTS = ('t1', 'wrench', 'accel', 'oc')
CONTACT_PART = 'contact'
CRITERIA_KEYS = {
    'hic15': ('hic15', 'hic15_t1_s', 'hic15_t2_s'),
    'hic36': ('hic36', 'hic36_t1_s', 'hic36_t2_s'),
    'nkm': ('nkm_max', 'nkm_max_case', 'nfa', 'nea', 'nfp', 'nep'),
    'nic': ('nic', 'nic_t_s'),
    'nij': ('nij_max', 'nij_max_case'),
}
VALUE_KEY = {'hic15': 'hic15', 'hic36': 'hic36', 'nkm': 'nkm_max', 'nic': 'nic',
             'nij': 'nij_max'}

PARAMS = (
    ParamSpec('thresholds_file', '', "threshold table ('' = the package's "
              'config/criteria_thresholds.yaml)'),
    ParamSpec('filter_enabled', False, 'apply the SAE J211 channel filters to the final '
              'values (the running values are unfiltered)'),
    ParamSpec('nic_window_s', 0.15, 'NIC window from the first sample', 's', 0.001, 10.0),
    ParamSpec('running_every_n', 100, 'publish running values every n samples', 'samples',
              1, 1000000),
    ParamSpec('output_json', '', "write the final report to this JSON file ('' = none)"),
    ParamSpec('ack_every_n', 16, 'acknowledge progress every n handled samples', 'samples',
              1, 100000),
    ParamSpec('diagnostics_period_s', 0.5, '/diagnostics period', 's', 0.05, 60.0),
    ParamSpec('exit_after_run', False, 'end the process after the first run has ended'),
    ParamSpec('head_restraint', False, 'the dynamics has a head restraint: join '
              '/enm2d/head_restraint_wrench into every sample and end the NIC window at the '
              'end of contact (false: that topic is ignored; module doc)'),
    ParamSpec('protocol_file', '', "assessment protocol: a path, or relative to config/ "
              "(e.g. assessment/euroncap_whiplash.yaml); rated at run end ('' = none)"),
    ParamSpec('protocol_test', '', "the protocol's test this run is ('' = its first test)"),
)


def criteria_config(values):
    """Return the CriteriaConfig the parameters describe."""
    return CriteriaConfig(filter_enabled=values['filter_enabled'],
                          nic_window_s=values['nic_window_s'],
                          thresholds_path=values['thresholds_file'] or None)


class Criteria(StatusNotes, Node):
    """Online injury criteria (module docstring)."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.values = declare_parameters(self, PARAMS, assessment.protocol_check)
        self.config = criteria_config(self.values)
        self.thresholds = load_thresholds(self.config.thresholds_path)
        self.protocol, self.protocol_test = assessment.load_node_protocol(self.values)
        self.streaming = StreamingCriteria(self.config)
        with compile_notice(self.get_logger().info, 'the criteria kernels'):
            warm_up_criteria(self.config)   # kernels loaded now, not at a run's first samples
        self.gate = RawSampleGate()
        pub = self.create_publisher
        self.criteria_pub = pub(DiagnosticArray, CRITERIA_TOPIC, qos.RESULT_QOS)
        self.hic36_pub = pub(Float64, HIC36_TOPIC, qos.RESULT_QOS)
        self.nkm_pub = pub(Float64, NKM_TOPIC, qos.RESULT_QOS)
        self.diag_pub = pub(DiagnosticArray, '/diagnostics', qos.DIAGNOSTICS_QOS)
        sub = self.create_subscription
        # The streams as bytes, each message read without a message class (module doc).
        quiet = {'event_callbacks': qos.STREAM_SUB_EVENTS, 'raw': True}
        streams = ((JointTrajectory, T1_TOPIC, self._on_t1),
                   (WrenchStamped, DYNAMICS_TOPICS['upper_neck_wrench'], self._on_wrench),
                   (AccelStamped, DYNAMICS_TOPICS['head_accel'], self._on_accel),
                   (AccelStamped, DYNAMICS_TOPICS['oc_accel'], self._on_oc))
        streams += ((WrenchStamped, RESTRAINT_TOPIC, self._on_contact),)
        subscriptions = tuple(
            sub(msg_type, topic, self._drained(handler), qos.STREAM_QOS, **quiet)
            for msg_type, topic, handler in streams)
        self.input_subs = subscriptions[:len(PARTS)]
        self.contact_sub = subscriptions[-1]
        self._handlers = tuple((subscription, handler) for subscription, (_t, _n, handler)
                               in zip(subscriptions, streams))
        self.create_timer(self.values['diagnostics_period_s'], self._publish_diagnostics)
        # the run protocol (announcements, ready, progress, the end): nodes/run_consumer.py
        self.consumer = RunConsumer(self, NODE_NAME, self._start_run, self._run_over,
                                    self._inputs_matched, self.values['ack_every_n'],
                                    on_progress=self._on_progress)
        self.reporter = self.consumer.reporter
        self.done = False
        self.runs_finished = 0
        self._reset_run_state()
        self.get_logger().info(f'thresholds {self.thresholds_path_text()}; filters '
                               f'{"on" if self.config.filter_enabled else "off"}; head '
                               f'restraint {"on" if self.values["head_restraint"] else "off"}; '
                               f'protocol '
                               f'{self.values["protocol_file"] or "none"}')

    @property
    def parts(self):
        """The parts a sample needs: the contact too with ``head_restraint`` true."""
        return PARTS + ((CONTACT_PART,) if self.values['head_restraint'] else ())

    def thresholds_path_text(self):
        """Return the threshold table in use, for the log."""
        return self.values['thresholds_file'] or 'config/criteria_thresholds.yaml (package)'
    # ---------------------------------------------------------------- run lifecycle

    @property
    def run(self):
        """The current run's announcement (None before the first)."""
        return self.consumer.run

    @property
    def ended(self):
        """The current run's last announcement once it has ended or was aborted, else None."""
        return self.consumer.ended

    def _reset_run_state(self):
        """Forget what the previous run left: the join, the final report, the worst level."""
        self.pending = {}
        self.final = None
        self.last_error = ''
        self.worst_level = 'OK'
        self.dynamics_failure = ''
        self.lost_samples = 0
        self.contact_messages = 0
        self.seat_error = ''

    def _start_run(self, announcement):
        self._reset_run_state()     # first: a refusal of new parameters below is reported
        values = current(self, PARAMS)
        if values != self.values:
            try:
                config = criteria_config(values)
                thresholds = load_thresholds(config.thresholds_path)
                protocol = assessment.load_node_protocol(values)
            except Enm2dError as error:
                self._note('ERROR', f'new parameters refused for run {announcement.run_id}, '
                                    f'keeping the previous ones: {error}')
            else:
                self.values, self.config, self.thresholds = values, config, thresholds
                self.protocol, self.protocol_test = protocol
        self.streaming = StreamingCriteria(self.config)
        self.gate.reset(announcement.period_ns)
        self.reporter.every_n = self.values['ack_every_n']
        self.get_logger().info(f'run {announcement.run_id}: ready')

    def _run_over(self, _ended):
        """Finalize the run (over: nodes/run_consumer.py); end the process if asked to."""
        self._finalize()
        self.runs_finished += 1
        if self.values['exit_after_run']:
            # the last progress must reach the generator before this process goes
            self._ack()
            self.consumer.progress_pub.wait_for_all_acked(Duration(seconds=5.0))
            self.done = True

    # ---------------------------------------------------------------- the join

    def _drained(self, handler):
        """Return a callback: handle the message, then all that is queued on the streams."""
        def on_message(data):
            handler(data)
            self._drain()
        return on_message

    def _drain(self):
        """Take what is queued on the input streams, round by round (nodes/draining.py).

        The join below does not depend on the order between streams (each stream is in
        time order), so taking one stream's backlog before another's changes nothing.
        """
        for _ in range(16):
            taken_any = False
            for subscription, handler in self._handlers:
                for data, _info in draining.take_queued(subscription):
                    taken_any = True
                    handler(data)
            if not taken_any:
                return

    def _on_t1(self, data):
        decision = self.gate.decide(data)
        if decision.kind == 'no_run':
            return
        if decision.level != 'OK':
            self._note(decision.level, decision.reason)
        if not decision.accepted or self.dynamics_failure:
            self._handled(decision.stamp_ns)
            return
        self._part(decision.stamp_ns, 't1', float(decision.sample.acc[0]))

    def _read(self, data, msg_type, topic):
        try:
            return conversions.stamped_six_from_bytes(data, msg_type)
        except InputDataError as error:
            self._note('ERROR', f'{topic}: message ignored: {error}')
            return None, None

    def _on_wrench(self, data):
        stamp_ns, values = self._read(data, WrenchStamped, DYNAMICS_TOPICS['upper_neck_wrench'])
        if stamp_ns is not None:
            self._part(stamp_ns, 'wrench', conversions.in_plane_values(values))

    def _on_accel(self, data):
        stamp_ns, values = self._read(data, AccelStamped, DYNAMICS_TOPICS['head_accel'])
        if stamp_ns is not None:
            ax, az, _alpha = conversions.in_plane_values(values)
            self._part(stamp_ns, 'accel', (ax, az))

    def _on_oc(self, data):
        stamp_ns, values = self._read(data, AccelStamped, DYNAMICS_TOPICS['oc_accel'])
        if stamp_ns is not None:
            self._part(stamp_ns, 'oc', conversions.in_plane_values(values)[0])

    def _on_contact(self, data):
        if self.run is None or self.final is not None:
            return
        stamp_ns, values = self._read(data, WrenchStamped, RESTRAINT_TOPIC)
        if stamp_ns is None:
            return
        self.contact_messages += 1
        if self.values['head_restraint']:
            fx, fz, _my = conversions.in_plane_values(values)
            self._part(stamp_ns, CONTACT_PART, contact_from_force(fx, fz))
        elif self.contact_messages == 1:
            self._note('WARN', f'{RESTRAINT_TOPIC} is published but head_restraint is false: '
                               'the NIC window is the fixed one, not the end of contact')

    def _part(self, stamp_ns, part, value):
        if self.run is None or self.final is not None:
            return
        record = self.pending.setdefault(stamp_ns, {})
        record[part] = value
        if len(record) < len(self.parts):
            return
        del self.pending[stamp_ns]
        self._drop_lost_before(stamp_ns)
        self._feed(stamp_ns, record)
        self._handled(stamp_ns)

    def _drop_lost_before(self, stamp_ns):
        # Each stream arrives in time order: a pending record older than a complete one
        # will never complete. Its T1 sample counts as handled; the loss is an error.
        lost = sorted(s for s in self.pending if s < stamp_ns)
        for old in lost:
            record = self.pending.pop(old)
            missing = [part for part in self.parts if part not in record]
            self.lost_samples += 1
            self._note('ERROR', f'sample at t = {conversions.ns_to_s(old):.6f} s lost: '
                                f'{missing} never arrived; not evaluated')
            if 't1' in record:
                self._handled(old)

    def _feed(self, stamp_ns, record):
        t_s = conversions.ns_to_s(stamp_ns)
        (fx, fz, my), (ax, az) = record['wrench'], record['accel']
        try:
            running = self.streaming.update(t_s, ax, az, fx, fz, my,
                                            t1_ax_mps2=record['t1'], oc_ax_mps2=record['oc'],
                                            contact_active=record.get(CONTACT_PART))
        except Enm2dError as error:
            self._note('ERROR', f'criteria sample at t = {t_s:.6f} s refused: {error}')
            return
        if self.streaming.n_samples % self.values['running_every_n'] == 0:
            self._publish_values(running, 'running', stamp_ns)

    def _handled(self, stamp_ns):
        self.consumer.handled(stamp_ns)

    def _on_progress(self, node, _handled, reason):
        """Take a progress report of this run (RunConsumer's on_progress).

        When the dynamics reports that it cannot go on, the samples waiting for its outputs
        are handled without them.
        """
        if node != DYNAMICS_NODE_NAME or not reason or self.dynamics_failure:
            return
        self.dynamics_failure = reason
        self._note('ERROR', f'the dynamics cannot go on: {reason}')
        for stamp_ns, record in sorted(self.pending.items()):
            if 't1' in record:
                self._handled(stamp_ns)
        self.pending = {}

    # ---------------------------------------------------------------- results

    def _finalize(self):
        run = self.run
        stamp_ns = int(run.t0_ns + run.period_ns * max(self.ended.published - 1, 0))
        problems = []
        if self.ended.state == 'aborted':
            problems.append(f'run aborted: {self.ended.reason}')
        if self.dynamics_failure:
            problems.append(f'the dynamics failed: {self.dynamics_failure}')
        if self.gate.degraded:
            problems.append(f'{self.gate.missing_samples} T1 samples missing (gaps)')
        if self.gate.rejected:
            problems.append(f'{self.gate.rejected} T1 samples rejected')
        if self.lost_samples:
            problems.append(f'{self.lost_samples} samples lost in transport')
        if self.values['head_restraint'] and not self.contact_messages:
            problems.append(f'head_restraint is true but no {RESTRAINT_TOPIC} arrived (the '
                            'dynamics publishes it only with restraint_file set)')
        try:
            with compile_notice(self.get_logger().info, 'the end-of-run criteria kernels'):
                seat = self._seat_criteria()
                config = self.config
                if seat is not None and seat.window_end_s == seat.contact.t_end_s:
                    # NIC to the end of head-restraint contact, as the seat tests define it
                    config = dataclasses.replace(config,
                                                 nic_contact_time_s=seat.contact.t_end_s)
                report = self.streaming.finalize(config)
        except Enm2dError as error:
            self._note('ERROR', f'run {run.run_id}: no final criteria: {error}')
            problems.append(f'no final criteria: {error}')
            self.final = {'run_id': run.run_id, 'error': str(error), 'valid': False,
                          'problems': problems, 'n_samples': self.streaming.n_samples}
            summary = {'phase': 'final', 'run_id': run.run_id,
                       'n_samples': self.streaming.n_samples, 'valid': False,
                       'problems': '; '.join(problems)}
            self.criteria_pub.publish(conversions.diagnostic_array(stamp_ns, [
                conversions.diagnostic_status(f'{NODE_NAME}: summary', 'ERROR',
                                              f'no final values of run {run.run_id}',
                                              summary)]))
            self._write_json()
            return
        values = report.to_dict()
        self.final = dict(values, run_id=run.run_id, n_samples=self.streaming.n_samples,
                          source=run.source, problems=problems,
                          valid=not problems)
        self.final['summary_table'] = self.summary_table()
        extra = self._assessment_statuses(seat)
        self._publish_values(values, 'final', stamp_ns, report.status, problems, extra)
        self.get_logger().info(self.final['summary_table']
                               + ''.join(f'\n{text}' for text in self._assessment_log())
                               + f'\n(process CPU {time.process_time():.2f} s)')
        if problems:
            self._note('ERROR', f'run {run.run_id} criteria are not those of a clean run: '
                                + '; '.join(problems))
        self._write_json()

    def _seat_criteria(self):
        """Return the rear-impact criteria with a restraint or a protocol (else None)."""
        if not self.values['head_restraint'] and self.protocol is None:
            return None
        try:
            return self.streaming.finalize_rear_impact(assessment.seat_config(self.values))
        except Enm2dError as error:
            self._note('ERROR', f'run {self.run.run_id}: no rear-impact criteria: {error}')
            self.seat_error = str(error)
            return None

    def _assessment_statuses(self, seat):
        """Return the rear_impact and rating statuses (and keep them in the final report)."""
        if not self.values['head_restraint'] and self.protocol is None:
            return []
        name = f'{NODE_NAME}: rear_impact'
        if seat is None:
            self.final['rear_impact'] = {'error': self.seat_error}
            return [conversions.diagnostic_status(name, 'ERROR', self.seat_error, {})]
        values = assessment.rear_impact_values(seat, self.values['head_restraint'])
        self.final['rear_impact'] = seat.to_dict()
        statuses = [conversions.diagnostic_status(name, 'OK', f'final rear-impact criteria '
                                                  f'of run {self.run.run_id}', values)]
        if self.protocol is not None:
            rating = assessment.rate_run(self.protocol, self.protocol_test, seat,
                                         f'#{self.run.run_id}')
            values = assessment.rating_values(rating, self.protocol_test)
            self.final['rating'] = rating.to_dict()
            self.final['rating_table'] = values['table']
            text = (f'rating of run {self.run.run_id} as {self.protocol_test}: '
                    + ('complete' if rating.complete else
                       f'INCOMPLETE, {len(rating.missing)} gap(s)'))
            statuses.append(conversions.diagnostic_status(
                f'{NODE_NAME}: rating', 'OK' if rating.complete else 'WARN', text, values))
        return statuses

    def _assessment_log(self):
        """Return the rear-impact line and the rating table for the end-of-run log."""
        lines = []
        seat = self.final.get('rear_impact', {})
        if seat.get('window_end_s') is not None:
            lines.append(f'rear impact: T-HRC {_ms(seat["t_hrc_start_s"])} - '
                         f'{_ms(seat["t_hrc_end_s"])} ms, NIC {seat["nic"]:.4g} m^2/s^2 at '
                         f'{_ms(seat["nic_t_s"])} ms (window to {_ms(seat["window_end_s"])} '
                         'ms)')
        if 'rating_table' in self.final:
            lines.append(self.final['rating_table'])
        return lines

    def _write_json(self):
        path = self.values['output_json']
        if path:
            folder = os.path.dirname(os.path.abspath(path))
            os.makedirs(folder, exist_ok=True)
            # written whole, then renamed: `enm2d bringup` prints the table as soon as the
            # file exists, while the nodes are still shutting down
            partial = f'{path}.partial'
            with open(partial, 'w', encoding='utf-8') as handle:
                json.dump(self.final, handle, indent=2)
            os.replace(partial, path)

    def summary_table(self):
        """Return the final values as a text table (criterion, value, time, status)."""
        final = self.final
        lines = [f'run {final["run_id"]} criteria ({final["n_samples"]} samples, '
                 f'{"J211-filtered" if final["filtered"] else "unfiltered"}; '
                 f'{final["source"]})',
                 f'{"criterion":<10} {"value":>12} {"at / window (ms)":>22}  status']
        rows = (('HIC15', 'hic15', ('hic15_t1_s', 'hic15_t2_s'), 'hic15_status'),
                ('HIC36', 'hic36', ('hic36_t1_s', 'hic36_t2_s'), 'hic36_status'),
                ('Nkm', 'nkm_max', ('nkm_max_t_s',), 'nkm_status'),
                ('NIC', 'nic', ('nic_t_s',), 'nic_status'),
                ('Nij', 'nij_max', ('nij_max_t_s',), 'nij_status'))
        for label, key, times, status_key in rows:
            value = final.get(key)
            text = '-' if value is None else f'{value:.4g}'
            moments = [final.get(t) for t in times]
            when = ('-' if any(m is None for m in moments)
                    else ' - '.join(f'{m * 1e3:.2f}' for m in moments))
            case = f' ({final["nkm_max_case"]})' if key == 'nkm_max' else ''
            lines.append(f'{label + case:<10} {text:>12} {when:>22}  {final[status_key]}')
        lines.append(f'overall status {final["status"]}'
                     + ('' if final['valid'] else '; NOT VALID: ' + '; '.join(final['problems'])))
        return '\n'.join(lines)

    def _publish_values(self, values, phase, stamp_ns, statuses=None, problems=(), extra=()):
        status_msgs = []
        for criterion, keys in CRITERIA_KEYS.items():
            value = values.get(VALUE_KEY[criterion])
            level = (statuses[criterion] if statuses is not None
                     else self.thresholds.status(criterion, value))
            shown = {key: ('' if values.get(key) is None else values.get(key))
                     for key in keys}
            shown['status'] = level.value
            status_msgs.append(conversions.diagnostic_status(
                f'{NODE_NAME}: {criterion}', bytes([level.diagnostic_level]),
                f'{phase} {criterion} {level.value}', shown))
        summary = {'phase': phase, 'run_id': self.run.run_id,
                   'n_samples': self.streaming.n_samples, 'valid': not problems,
                   'problems': '; '.join(problems)}
        if phase == 'final':
            summary.update({k: ('' if v is None else v) for k, v in values.items()})
        worst = max((s.level for s in status_msgs), default=b'\x00')
        status_msgs.append(conversions.diagnostic_status(
            f'{NODE_NAME}: summary', b'\x02' if problems else worst,
            f'{phase} values of run {self.run.run_id}', summary))
        status_msgs += extra
        self.criteria_pub.publish(conversions.diagnostic_array(stamp_ns, status_msgs))
        if values.get('hic36') is not None:
            self.hic36_pub.publish(Float64(data=float(values['hic36'])))
        if values.get('nkm_max') is not None:
            self.nkm_pub.publish(Float64(data=float(values['nkm_max'])))

    # ---------------------------------------------------------------- reporting

    def _ack(self):
        self.consumer.ack()

    def _inputs_matched(self):
        """Ready once every input stream has a matched publisher."""
        needed = self.input_subs + ((self.contact_sub,) if CONTACT_PART in self.parts else ())
        return all(subscription.get_publisher_count() >= 1 for subscription in needed)

    def _publish_diagnostics(self):
        values = {'run_id': self.run.run_id if self.run else 0,
                  'samples_handled': self.reporter.handled,
                  'samples_evaluated': self.streaming.n_samples,
                  'pending': len(self.pending), 'rejected': self.gate.rejected,
                  'gaps': self.gate.counts['gap'], 'lost': self.lost_samples,
                  'final': self.final is not None,
                  'last_error': self.last_error, 'runs_finished': self.runs_finished}
        status = conversions.diagnostic_status(f'{NODE_NAME}: run', self.worst_level,
                                               self.last_error or 'OK', values)
        self.diag_pub.publish(conversions.diagnostic_array(0, [status]))


def _ms(t_s):
    return '-' if t_s is None else f'{t_s * 1e3:.2f}'


def main(args=None):
    """Run the criteria node until Ctrl-C (or the end of a run with exit_after_run)."""
    return run_node(Criteria, args)


if __name__ == '__main__':
    sys.exit(main())
