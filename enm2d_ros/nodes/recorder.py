"""ROS 2 node ``enm2d_recorder``: records the node network into a rosbag2 bag (MCAP, metadata v9).

Records every topic that is named in ``topics`` or starts with one of ``topic_prefixes``
(default: every ``/enm2d/...`` topic -- T1 motion, the dynamics' outputs, the criteria,
the run protocol -- plus ``/clock`` and ``/diagnostics``), less ``exclude_topics``. Topics
are found in the ROS graph every ``discovery_period_s`` and subscribed with ``raw=True``: the
bag holds the exact bytes the publisher serialized (rclpy's ``serialize_message`` can add
bytes, ros2-notes.md). Writing goes through :class:`enm2d_ros.bags.writer.BagWriter`: MCAP
storage, metadata.yaml version 9 with the publishers' offered QoS and the Jazzy type hashes,
optional size splitting and zstd chunks. The bag time of a message is its DDS reception time
(system clock, ns since the epoch), as rosbag2 records it; with ``use_sim_time`` the node
clock at reception.

Flow control (nodes/flow_control.py): the recorder is a consumer of the T1 stream and
publishes its progress on ``/enm2d/progress``; list it (``enm2d_recorder``) in the
generator's ``flow_control.consumers`` and the generator never outruns it. A T1 sample is
**handled** by the recorder when

* the T1 message is written to the bag, and
* when the run has a dynamics node (``flow_control.outputs_from``, default enm2d_dynamics):
  for a sample the dynamics accepts (the same gate, nodes/run_protocol.py), a message with a
  stamp at or after the sample's is written on every topic of ``flow_control.outputs``
  (default the four per-sample streams joint_states, upper_neck_wrench, head_accel,
  oc_accel); a sample the gate rejects is handled at once, and so is every sample after the
  followed node reported that it cannot go on (a simulation failure, carried by its
  progress report on /enm2d/progress: the run protocol).

So at most ``window`` samples, and the dynamics' outputs for them, are ever unwritten, which
no queue depth (nodes/qos.py) can overflow. The recorder reports ready for a run only when
it is subscribed to the T1 stream and (with a dynamics) to every output topic, each matched
with a publisher, the dynamics has reported ready too, and every other consumer named in the
run announcement (e.g. the criteria node) has reported ready with each wanted topic it
publishes subscribed and matched: nothing of the run is missed.

End of a run (``/enm2d/run`` says ended or aborted): once every published sample is
handled, the recorder waits for the final report of ``end.final_from`` (default
enm2d_criteria, if it took part in the run) on ``/enm2d/criteria``, up to
``end.timeout_s``, then ``end.settle_s`` for the last latched values and diagnostics; it
then flushes the bag and, with ``exit_after_run``, closes it and exits.

Flushing and what a kill leaves (docs/bags.md): buffered messages are written to the file at
least every ``flush_interval_s`` (at a message, and from a timer while idle) and at every
run end; SIGINT and SIGTERM close the bag (summary, footer, metadata.yaml). After SIGKILL,
everything received more than ``flush_interval_s`` + the timer period before the kill is
readable through ``BagReader(path, recover=True)`` / ``enm2d bag recover``.
"""

import collections
import datetime
import os
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.serialization import deserialize_message

from enm2d_ros.bags.cdr import header_stamp_ns, starts_with_header
from enm2d_ros.bags.topics import CRITERIA_TOPIC, T1_MOTION_TOPIC
from enm2d_ros.bags.writer import BagWriter, default_bag_name
from enm2d_ros.core.errors import BagError, Enm2dError, InputDataError, ParameterError
from enm2d_ros.nodes import bag_topics, conversions, draining, qos
from enm2d_ros.nodes.clean_exit import run_until_stopped
from enm2d_ros.nodes.list_params import declare_string_lists
from enm2d_ros.nodes.params import ParamSpec, current, declare_parameters
from enm2d_ros.nodes.run_consumer import RunConsumer
from enm2d_ros.nodes.status_notes import StatusNotes
from enm2d_ros.nodes.t1_gate import RawSampleGate

NODE_NAME = 'enm2d_recorder'
DEFAULT_OUTPUTS = ('/enm2d/joint_states', '/enm2d/upper_neck_wrench', '/enm2d/head_accel',
                   '/enm2d/oc_accel')
"""The dynamics' streams with one message per accepted T1 sample, stamped with its time."""

PARAMS = (
    ParamSpec('output_dir', '.', 'folder in which the bag directory is created',
              read_only=True),
    ParamSpec('bag_name', '', "bag directory name ('' = rosbag2_YYYY_MM_DD-HH_MM_SS, local "
              'time at start); it must not exist', read_only=True),
    ParamSpec('compression', 'zstd', "MCAP chunk compression ('' = none)",
              choices=('', 'zstd'), read_only=True),
    ParamSpec('split_size_mb', 0.0, 'start a new MCAP file once one reaches this size '
              '(0 = never split)', 'MB', 0.0, 1.0e6, read_only=True),
    ParamSpec('flush_interval_s', 1.0, 'buffered messages reach the file at least this '
              'often: bounds what a SIGKILL loses', 's', 0.01, 60.0, read_only=True),
    ParamSpec('discovery_period_s', 0.2, 'how often the ROS graph is searched for new '
              'topics to record', 's', 0.01, 60.0, read_only=True),
    ParamSpec('exit_after_run', False, 'close the bag and end the process after the first '
              'run has ended'),
    ParamSpec('flow_control.enabled', True, 'publish progress on /enm2d/progress (list '
              "enm2d_recorder in the generator's flow_control.consumers)"),
    ParamSpec('flow_control.outputs_from', 'enm2d_dynamics', "node whose outputs a sample "
              "waits for before it is handled ('' = the T1 message alone)", read_only=True),
    ParamSpec('ack_every_n', 16, 'acknowledge progress every n handled samples', 'samples',
              1, 100000),
    ParamSpec('end.final_from', 'enm2d_criteria', "at the end of a run, wait for this node's "
              "final report on /enm2d/criteria if it took part ('' = do not wait)"),
    ParamSpec('end.timeout_s', 10.0, 'longest wait for the final report', 's', 0.0, 3600.0),
    ParamSpec('end.settle_s', 0.5, 'time given after the final report for the last '
              'values and diagnostics', 's', 0.0, 60.0),
    ParamSpec('diagnostics_period_s', 0.5, '/diagnostics period', 's', 0.05, 60.0),
)

LIST_PARAMS = (
    ParamSpec('topics', ('/clock', '/diagnostics'), 'topics recorded by exact name',
              read_only=True),
    ParamSpec('topic_prefixes', ('/enm2d/',), 'every topic whose name starts with one of '
              'these is recorded', read_only=True),
    ParamSpec('exclude_topics', (), 'topics never recorded', read_only=True),
    ParamSpec('custom_data', (), "KEY=VALUE pairs for metadata.yaml's custom_data",
              read_only=True),
    ParamSpec('flow_control.outputs', DEFAULT_OUTPUTS, 'output topics a sample waits for '
              '(with flow_control.outputs_from)', read_only=True),
)


class _Topic:
    """One recorded topic."""

    __slots__ = ('name', 'msgtype', 'subscription', 'count', 'role')

    def __init__(self, name, msgtype, role):
        self.name, self.msgtype, self.role = name, msgtype, role
        self.subscription = None
        self.count = 0


class _Run:
    """What the recorder knows about the current run."""

    def __init__(self, announcement, outputs_from, outputs):
        self.announcement = announcement
        self.run_id = announcement.run_id
        self.outputs_from = outputs_from
        self.follow = bool(outputs_from)
        self.outputs = tuple(outputs) if outputs_from else ()
        self.last_output_ns = {topic: -1 for topic in self.outputs}
        self.pending = collections.deque()
        self.participants = set()
        self.ready = False
        self.waiting = []
        self.outputs_failed = False
        self.final_seen = False
        self.handled_wall = None
        self.final_wall = None
        self.finished = False
        self.start_wall = time.monotonic()
        self.start_cpu = time.process_time()
        self.handled_cpu = None


def _custom_pairs(items):
    pairs = {}
    for item in items:
        key, sep, value = item.partition('=')
        if not sep or not key:
            raise ParameterError(f'custom_data entry {item!r}: expected KEY=VALUE')
        pairs[key] = value
    return pairs


class Recorder(StatusNotes, Node):
    """Records the network's topics into a bag, taking part in flow control (module doc)."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.values = declare_parameters(self, PARAMS)
        self.values.update(declare_string_lists(self, LIST_PARAMS))
        values = self.values
        self.selected_names = set(values['topics'])
        self.prefixes = tuple(values['topic_prefixes'])
        self.excluded = set(values['exclude_topics'])
        custom = _custom_pairs(values['custom_data'])
        self._check_selection()
        self.gate = RawSampleGate()
        self.run = None
        self.recorded = {}
        self.skipped = {}
        self.done = False
        self.exit_status = 0
        self.last_error = ''
        self.worst_level = 'OK'
        self.runs_finished = 0
        self._last_wait_log = 0.0
        self.use_sim_time = bool(self.get_parameter('use_sim_time').value)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics',
                                              qos.DIAGNOSTICS_QOS)
        # The run protocol (announcements, progress, the run's end: nodes/run_consumer.py)
        self.consumer = RunConsumer(self, NODE_NAME, self._start_run, self._run_over,
                                    ready=self._ready, every_n=values['ack_every_n'],
                                    on_progress=self._on_progress, end_on_count=False)
        self.consumer.enabled = values['flow_control.enabled']
        self.writer = self._open_bag(custom)
        self.create_timer(values['discovery_period_s'], self._discover)
        self.create_timer(values['flush_interval_s'] / 4.0, self._flush_due)
        self.create_timer(0.05, self._tick)
        self.create_timer(values['diagnostics_period_s'], self._publish_diagnostics)
        self._discover()
        self.get_logger().info(
            f'recording into {self.writer.path} (compression '
            f'{values["compression"] or "none"}, flush every {values["flush_interval_s"]:g} s'
            + (f', split at {values["split_size_mb"]:g} MB' if values['split_size_mb'] else '')
            + f'): topics {sorted(self.selected_names)} and prefixes {list(self.prefixes)}'
            + (f', except {sorted(self.excluded)}' if self.excluded else ''))

    # ---------------------------------------------------------------- setup

    def _check_selection(self):
        values = self.values
        if values['flow_control.enabled'] and not self.wanted(T1_MOTION_TOPIC):
            raise ParameterError(f'flow_control.enabled needs {T1_MOTION_TOPIC} recorded (it '
                                 'is excluded or not selected)')
        if values['flow_control.outputs_from']:
            missing = [t for t in values['flow_control.outputs'] if not self.wanted(t)]
            if missing:
                raise ParameterError(f'flow_control.outputs {missing} are not recorded: a '
                                     'sample cannot wait for them (record them, or set '
                                     "flow_control.outputs_from to '')")

    def _open_bag(self, custom):
        values = self.values
        name = values['bag_name'] or default_bag_name()
        path = os.path.join(values['output_dir'] or '.', name)
        custom = dict(custom)
        custom.setdefault('enm2d.recorded_by', f'{NODE_NAME} (enm2d_ros)')
        custom.setdefault('enm2d.recording_started',
                          datetime.datetime.now().astimezone().isoformat(timespec='seconds'))
        split = values['split_size_mb']
        writer = BagWriter(path, compression=values['compression'] or None,
                           split_size_bytes=int(split * 1e6) if split else None,
                           flush_interval_s=values['flush_interval_s'], custom_data=custom)
        return writer.open()

    def wanted(self, topic):
        """Return True if ``topic`` is to be recorded (selected and not excluded)."""
        if topic in self.excluded:
            return False
        return topic in self.selected_names or topic.startswith(self.prefixes)

    def _discover(self):
        self._scan_graph()
        if self.run is not None and not self.run.ready:
            self._check_ready()

    def _scan_graph(self):
        """Subscribe to every wanted topic that has a publisher in the ROS graph now."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self.recorded or topic in self.skipped or not self.wanted(topic):
                continue
            if not self.get_publishers_info_by_topic(topic):
                continue  # only subscribers so far: the offered QoS is not known yet
            self._consider(topic, types)

    def _consider(self, topic, types):
        """Subscribe to a wanted topic not recorded yet (or skip it, saying why)."""
        if len(types) != 1:
            self._skip(topic, f'published with several types {types}')
        else:
            self._subscribe(topic, types[0])

    def _skip(self, topic, reason):
        self.skipped[topic] = reason
        self._note('WARN', f'not recording {topic}: {reason}')

    def _subscribe(self, topic, msgtype):
        try:
            msg_class = bag_topics.message_class(msgtype)
            self.writer.add_topic(topic, msgtype, bag_topics.offered_qos(self, topic))
        except BagError as error:
            self._skip(topic, str(error))
            return
        role = None
        if topic == T1_MOTION_TOPIC:
            role = 't1'
        elif topic in self.values['flow_control.outputs']:
            role = 'output'
        elif topic == CRITERIA_TOPIC:
            role = 'criteria'
        if role == 'output' and not starts_with_header(msgtype):
            self._skip(topic, f'flow_control.outputs needs stamped messages; {msgtype} has '
                              'no header')
            return
        entry = _Topic(topic, msgtype, role)
        entry.subscription = self.create_subscription(
            msg_class, topic, self._make_callback(entry),
            bag_topics.subscription_qos(self, topic), raw=True,
            event_callbacks=qos.STREAM_SUB_EVENTS)   # no QoS-event entities in the wait set
        self.recorded[topic] = entry
        self.get_logger().info(f'recording {topic} ({msgtype})')

    def _make_callback(self, entry):
        def on_message(data, info):
            self._record(entry, data, info)
            self._drain()
        return on_message

    def _drain(self):
        """Take what is queued on every recorded topic now: one wake-up, many messages.

        rclpy's executor rebuilds its wait set for every callback it runs (a few hundred
        microseconds with this node's entities); taking the queued messages directly, round
        after round over the topics, costs a few microseconds each (nodes/draining.py). At
        most ``draining.DRAIN_MAX`` per topic and round, so a busy topic cannot starve the
        others; the timers and the control subscriptions run between drains.
        """
        entries = list(self.recorded.values())
        for _ in range(16):
            taken_any = False
            for entry in entries:
                for data, info in draining.take_queued(entry.subscription):
                    taken_any = True
                    self._record(entry, data, info)
            if not taken_any:
                return

    # ---------------------------------------------------------------- recording

    def _bag_time_ns(self, info):
        if self.use_sim_time:
            return self.get_clock().now().nanoseconds
        received = info.get('received_timestamp') if info else None
        return int(received) if received else time.time_ns()

    def _record(self, entry, data, info):
        if self.writer is None or self.exit_status:
            return
        try:
            self.writer.write(entry.name, self._bag_time_ns(info), data)
        except (Enm2dError, OSError) as error:
            self._fail(f'writing {entry.name} to {self.writer.path} failed: {error}')
            return
        entry.count += 1
        role = entry.role
        if role is None or self.run is None:
            return
        if role == 't1':
            self._on_t1(data)
        elif role == 'output':
            self._on_output(entry, data)
        elif role == 'criteria':
            self._on_criteria(data)

    def _on_t1(self, data):
        run = self.run
        if run.finished:
            return
        accepted, stamp_ns, kind = self.gate.check_raw(data)
        if kind == 'no_run':
            return
        if not accepted or not run.follow or run.outputs_failed:
            self._handled(stamp_ns)
            return
        run.pending.append(stamp_ns)
        self._advance()

    def _on_output(self, entry, data):
        run = self.run
        if not run.follow or run.finished:
            return
        try:
            stamp_ns = header_stamp_ns(data)
        except InputDataError as error:
            self._note('ERROR', f'{entry.name}: message without a readable stamp: {error}')
            return
        if stamp_ns > run.last_output_ns[entry.name]:
            run.last_output_ns[entry.name] = stamp_ns
            if run.pending and run.pending[0] <= stamp_ns:
                self._advance()

    def _advance(self):
        run = self.run
        if not run.pending:
            return
        reached = min(run.last_output_ns.values())
        while run.pending and run.pending[0] <= reached:
            self._handled(run.pending.popleft())

    def _handled(self, stamp_ns):
        self.consumer.handled(stamp_ns)

    def _on_criteria(self, data):
        run = self.run
        name = self.values['end.final_from']
        if not name or run.final_seen:
            return
        msg = deserialize_message(bytes(data), DiagnosticArray)
        for status in msg.status:
            if status.name != f'{name}: summary':
                continue
            values = conversions.status_values(status)
            if values.get('phase') == 'final' and values.get('run_id') == str(run.run_id):
                run.final_seen = True
                run.final_wall = time.monotonic()

    # ---------------------------------------------------------------- the run protocol

    def _start_run(self, announcement):
        """Follow a newly announced run from its first sample (RunConsumer's on_start)."""
        values = current(self, PARAMS)
        self.values.update(values)
        previous = self.run
        if previous is not None and not previous.finished:
            self._note('WARN', f'run {previous.run_id} replaced by run {announcement.run_id} '
                               'before it ended')
        # outputs and outputs_from are read-only: the roles given at subscription time
        # (_subscribe) and the checks of _check_selection hold for every run
        self.run = _Run(announcement, values['flow_control.outputs_from'],
                        self.values['flow_control.outputs'])
        self.gate.reset(announcement.period_ns)
        self.consumer.reporter.every_n = values['ack_every_n']
        self.consumer.enabled = values['flow_control.enabled']
        self.writer.custom_data[f'enm2d.run.{announcement.run_id}.source'] = \
            announcement.source
        self.get_logger().info(f'run {announcement.run_id}: {announcement.n_planned} samples '
                               f'of {announcement.source}')

    def _on_progress(self, node, _handled, reason):
        """Take a progress report of this run (RunConsumer's on_progress).

        It says who takes part, and whether the followed node can go on.
        """
        run = self.run
        if run is None:
            return
        if node not in run.participants:
            run.participants.add(node)
            if not run.ready:
                self._check_ready()
        if reason and run.follow and node == run.outputs_from and not run.outputs_failed:
            # the followed node cannot go on (the run protocol carries its failure): its
            # outputs for the samples still pending will not come
            run.outputs_failed = True
            self._note('WARN', f'{run.outputs_from} cannot go on ({reason}); later samples '
                               'are handled without outputs')
            while run.pending:
                self._handled(run.pending.popleft())

    def _ready(self):
        """RunConsumer's ready: True once everything of the run can be recorded whole.

        A predicate: readiness is checked by ``_tick``, ``_discover`` and ``_on_progress``
        (checking it here too scanned the graph twice per 50 ms and sent 'ready' twice).
        """
        return self.run is not None and self.run.ready

    def _check_ready(self):
        run = self.run
        self._scan_graph()   # not only every discovery_period_s while a run waits for us
        reasons = []
        t1 = self.recorded.get(T1_MOTION_TOPIC)
        if t1 is None or t1.subscription.get_publisher_count() == 0:
            reasons.append(f'no publisher of {T1_MOTION_TOPIC} matched yet')
        if run.follow:
            if run.outputs_from not in run.participants:
                reasons.append(f'{run.outputs_from} has not reported ready')
            for topic in run.outputs:
                entry = self.recorded.get(topic)
                if entry is None or entry.subscription.get_publisher_count() == 0:
                    reasons.append(f'no publisher of {topic} matched yet')
        reasons.extend(self._consumers_not_covered(run))
        reasons = list(dict.fromkeys(reasons))     # a node both followed and a consumer
        run.waiting = reasons
        if reasons:
            now = time.monotonic()
            if now - self._last_wait_log > 5.0:
                self._last_wait_log = now
                self.get_logger().info(f'run {run.run_id}: not ready: ' + '; '.join(reasons))
            return
        run.ready = True
        self.consumer.ack()          # 'ready' goes out now, not at the next timer tick
        self.get_logger().info(f'run {run.run_id}: ready')

    def _consumers_not_covered(self, run):
        """Why the other consumers of the run are not yet recorded whole ([] when they are).

        Each consumer the generator waits for (the announcement's ``consumers``) must have
        reported ready, and every wanted topic it publishes must be subscribed here and
        matched: the generator starts the run only when all its consumers are ready, so a
        topic first found by the periodic discovery after that (a short run ends within one
        ``discovery_period_s``) would lose its first messages, or all of them. A topic
        several nodes publish (/diagnostics, /enm2d/progress) counts as matched once any of
        its publishers is.
        """
        reasons = []
        me = self.get_name()
        namespaces = None
        for name in run.announcement.consumer_names:
            if name == me:
                continue
            if name not in run.participants:
                reasons.append(f'{name} has not reported ready')
                continue
            if namespaces is None:
                namespaces = dict(self.get_node_names_and_namespaces())
            if name not in namespaces:
                reasons.append(f'{name} is not in the ROS graph yet')
                continue
            published = self.get_publisher_names_and_types_by_node(name, namespaces[name])
            for topic, types in published:
                if topic in self.skipped or not self.wanted(topic):
                    continue
                if topic not in self.recorded:
                    self._consider(topic, types)
                entry = self.recorded.get(topic)
                if entry is not None and entry.subscription.get_publisher_count() == 0:
                    reasons.append(f'no publisher of {topic} ({name}) matched yet')
        return reasons

    def _run_over(self, ended):
        """RunConsumer's on_end: every published sample handled, or the run aborted."""
        run = self.run
        if ended.state == 'aborted':
            self._note('WARN', f'run {run.run_id} aborted by its generator: {ended.reason}')
        run.handled_wall = time.monotonic()
        run.handled_cpu = time.process_time()

    def _tick(self):
        """Retry readiness, and finish a run whose end has come.

        Progress is re-sent by the RunConsumer's own timer.
        """
        run = self.run
        if run is None:
            return
        if not run.ready:
            self._check_ready()
        if run.handled_wall is None or run.finished:
            return
        now = time.monotonic()
        final_from = self.values['end.final_from']
        expects_final = (final_from and final_from in run.participants
                         and self.consumer.ended.state == 'ended'
                         and CRITERIA_TOPIC in self.recorded)
        if expects_final and not run.final_seen:
            if now - run.handled_wall < self.values['end.timeout_s']:
                return
            self._note('WARN', f'run {run.run_id}: no final report from {final_from} within '
                               f'{self.values["end.timeout_s"]:g} s')
        settle_from = run.final_wall if run.final_seen else run.handled_wall
        if now - settle_from < self.values['end.settle_s']:
            return
        self._finish_run()

    def _finish_run(self):
        run = self.run
        run.finished = True
        self.runs_finished += 1
        self.writer.flush()
        self.get_logger().info(
            f'run {run.run_id} {self.consumer.ended.state}: {self.consumer.reporter.handled} '
            f'samples handled in {run.handled_wall - run.start_wall:.3f} s (process CPU '
            f'{run.handled_cpu - run.start_cpu:.3f} s); {self.writer.message_count} messages '
            f'in {self.writer.path} so far (flushed)')
        if self.values['exit_after_run']:
            self.done = True

    # ---------------------------------------------------------------- output

    def _flush_due(self):
        if self.writer is not None:
            try:
                self.writer.flush_due()
            except (Enm2dError, OSError) as error:
                self._fail(f'flushing {self.writer.path} failed: {error}')

    def _fail(self, text):
        """Stop recording after a write error (the bag is closed with what it holds)."""
        self._note('ERROR', text + '; recording stopped')
        self.exit_status = 1
        self.done = True

    def _publish_diagnostics(self):
        run = self.run
        values = {'bag': str(self.writer.path) if self.writer else '',
                  'messages_written': self.writer.message_count if self.writer else 0,
                  'topics_recorded': len(self.recorded),
                  'counts': ' '.join(f'{t}={e.count}' for t, e in sorted(self.recorded.items())),
                  'topics_skipped': '; '.join(f'{t}: {r}' for t, r in self.skipped.items()),
                  'run_id': run.run_id if run else 0,
                  'samples_handled': self.consumer.reporter.handled if run else 0,
                  'pending': len(run.pending) if run else 0,
                  'ready': run.ready if run else False,
                  'waiting_for': '; '.join(run.waiting) if run else '',
                  'runs_finished': self.runs_finished, 'last_error': self.last_error}
        status = conversions.diagnostic_status(f'{NODE_NAME}: bag', self.worst_level,
                                               self.last_error or 'recording', values)
        self.diag_pub.publish(conversions.diagnostic_array(
            self.get_clock().now().nanoseconds, [status]))

    # ---------------------------------------------------------------- the end

    def close_bag(self):
        """Close the bag (summary, footer, metadata.yaml); return its path or None."""
        writer, self.writer = self.writer, None
        if writer is None:
            return None
        writer.close()
        counts = ', '.join(f'{t} {e.count}' for t, e in sorted(self.recorded.items()))
        print(f'{NODE_NAME}: bag {writer.path} closed: {writer.message_count} messages '
              f'({counts})', file=sys.stderr, flush=True)
        return writer.path

    def finish(self, signal_name):
        """Close the bag at the end of the process (called by the runner); return the status."""
        if signal_name:
            print(f'{NODE_NAME}: {signal_name} received, closing the bag', file=sys.stderr,
                  flush=True)
        try:
            self.close_bag()
        except (Enm2dError, OSError) as error:
            print(f'{NODE_NAME}: closing the bag failed: {error}', file=sys.stderr)
            return 1
        return self.exit_status


def main(args=None):
    """Record until SIGINT/SIGTERM (or the end of a run with exit_after_run)."""
    return run_until_stopped(Recorder, args)


if __name__ == '__main__':
    sys.exit(main())
