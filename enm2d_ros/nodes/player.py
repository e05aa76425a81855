"""ROS 2 node ``enm2d_player``: plays a bag, with its timing or as fast as flow control allows.

Publishes the bag's messages, as the exact recorded bytes, in bag order (bag time = the
recorder's reception time), on their topics or remapped ones (``remap``: ``/FROM:=/TO``),
with the recorded reliability and durability. ``rate`` scales the timing (2.0: twice as
fast); ``rate`` 0 publishes as fast as the consumers handle the T1 stream. ``topics`` picks
topics (empty: all but the run-protocol topics ``/enm2d/run`` and ``/enm2d/progress``,
which are never replayed), ``exclude_topics`` drops some; ``loop`` starts again at the end;
``publish_clock`` publishes ``/clock`` with the bag time (then the bag's own /clock is not
played).

Runs and flow control (nodes/run_protocol.py, nodes/flow_control.py): when the T1 stream
(``/enm2d/t1_motion`` of the bag) is played and ``announce_run`` is set, each pass through
the bag is a run: the player announces it on ``/enm2d/run`` (its recorded sample period
and first stamp, the number of T1 samples), waits until every node of
``flow_control.consumers`` has reported ready, keeps at most ``flow_control.window`` T1
samples unhandled by the slowest of them -- as the pulse generator does -- and announces
the end once all are handled; a consumer's failure report (it cannot go on) aborts the pass
with its reason. That source side of the run protocol is nodes/run_source.py, shared with
the pulse generator. So a recorded run's T1 motion drives the dynamics node again,
losslessly at any rate, and the dynamics reproduces the recorded outputs.

The whole bag is read once before anything is published: a truncated, corrupted or
unreadable bag is refused with an error naming the file (at launch: exit status 2; through
``~/start``: the service's answer). Services: ``~/start`` (Trigger: play from the start,
with the current parameters), ``~/stop`` (Trigger: stop, announcing the run aborted),
``~/pause`` (SetBool: true pauses, false resumes; the timing resumes where it stopped).
"""

import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_srvs.srv import SetBool, Trigger

from enm2d_ros.bags.cdr import header_stamp_ns
from enm2d_ros.bags.playback import PlaybackClock, nominal_period_ns, plan_playback
from enm2d_ros.bags.reader import BagReader
from enm2d_ros.bags.topics import CLOCK_TOPIC
from enm2d_ros.core.conventions import NS_PER_S
from enm2d_ros.core.errors import BagError, Enm2dError, InputDataError, ParameterError
from enm2d_ros.nodes import bag_topics, conversions, qos
from enm2d_ros.nodes.clean_exit import run_until_stopped
from enm2d_ros.nodes.list_params import declare_string_lists
from enm2d_ros.nodes.params import ParamSpec, current, declare_parameters
from enm2d_ros.nodes.run_protocol import RunAnnouncement
from enm2d_ros.nodes.run_source import RunSource

NODE_NAME = 'enm2d_player'
BATCH_MAX = 64
"""Most messages published per step (the executor serves services and progress between)."""

PARAMS = (
    ParamSpec('bag', '', "bag directory or .mcap file to play ('' = none yet: set it, then "
              'call ~/start)'),
    ParamSpec('recover', False, 'read a bag whose recorder was killed (no metadata.yaml) '
              'as far as it is intact'),
    ParamSpec('rate', 1.0, 'bag seconds per wall-clock second; 0 = as fast as the '
              'flow-control consumers go (lossless)', '', 0.0, 1000.0),
    ParamSpec('loop', False, 'start again at the end of the bag'),
    ParamSpec('start_on_launch', True, 'start playing at launch when a bag is given'),
    ParamSpec('start_paused', False, 'start a playback paused (resume with ~/pause false)'),
    ParamSpec('exit_at_end', False, 'end the process when a playback ends (never with loop)'),
    ParamSpec('publish_clock', False, 'publish /clock with the bag time of what is played'),
    ParamSpec('clock_period_s', 0.01, 'most bag time between two /clock messages', 's',
              1e-6, 10.0),
    ParamSpec('announce_run', True, 'when the T1 stream is played, announce each pass as a '
              "run on /enm2d/run and gate the stream by the consumers' progress"),
    ParamSpec('flow_control.window', 64, 'most T1 samples in flight beyond the slowest '
              'consumer', 'samples', 1, qos.FLOW_WINDOW_MAX),
    ParamSpec('flow_control.stall_timeout_s', 20.0, 'abort a pass when no consumer '
              'progress arrives for this long while samples are pending', 's', 0.1, 3600.0),
    ParamSpec('ready_timeout_s', 120.0, 'abort a pass whose consumers have not all '
              'reported ready after this long', 's', 0.1, 3600.0),
    ParamSpec('diagnostics_period_s', 0.5, '/diagnostics period', 's', 0.05, 60.0),
)

LIST_PARAMS = (
    ParamSpec('topics', (), 'bag topics to play (empty = all but /enm2d/run and '
              '/enm2d/progress)'),
    ParamSpec('exclude_topics', (), 'bag topics not to play'),
    ParamSpec('remap', (), "rules '/FROM:=/TO': publish bag topic FROM on TO"),
    ParamSpec('flow_control.consumers', ('enm2d_dynamics',), 'nodes whose progress gates '
              'the T1 stream (empty: no gating; then rate must be > 0)'),
)


class _Playlist:
    """A checked bag and what to play of it."""

    def __init__(self, values):
        self.path = values['bag']
        self.recover = values['recover']
        with BagReader(self.path, recover=self.recover) as bag:
            info = bag.info()
            self.plan = plan_playback(
                bag.topics, values['topics'], values['exclude_topics'], values['remap'],
                publish_clock=values['publish_clock'], where=str(self.path))
            if not self.plan.topics:
                raise ParameterError(f'{self.path}: no topic left to play')
            self.counts = dict.fromkeys(self.plan.topics, 0)
            t1_stamps = []
            t1 = self.plan.t1_topic
            # Read everything once: a bad bag is refused before anything is published.
            for raw in bag.raw_messages(self.plan.topics):
                self.counts[raw.topic] += 1
                if raw.topic == t1:
                    try:
                        t1_stamps.append(header_stamp_ns(raw.data))
                    except InputDataError as error:
                        raise BagError(f'{self.path}: {t1} message {len(t1_stamps)}: '
                                       f'{error}') from None
        self.qos = {t.name: bag_topics.publisher_qos(t.offered_qos) for t in info.topics
                    if t.name in self.counts}
        self.message_count = sum(self.counts.values())
        self.t1_count = len(t1_stamps)
        self.t1_t0_ns = t1_stamps[0] if t1_stamps else 0
        self.t1_period_ns = (nominal_period_ns(t1_stamps, f'{self.path} {t1}')
                             if len(t1_stamps) > 1 else 0)

    def describe(self):
        """Return what a run announcement says the samples come from."""
        return f'bag {self.path} ({self.plan.t1_topic}, {self.t1_count} samples)'


class _Pass:
    """One pass through the bag (``gated``: announced as a run, T1 stream flow-controlled)."""

    def __init__(self, run_id, gated):
        self.run_id = run_id
        self.gated = gated
        self.state = 'waiting'
        self.reader = None
        self.messages = None
        self.next = None
        self.published = 0
        self.t1_published = 0
        self.last_clock_ns = None


class Player(Node):
    """Plays bags back (module docstring)."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.values = declare_parameters(self, PARAMS)
        self.values.update(declare_string_lists(self, LIST_PARAMS))
        self.source = RunSource(self, lambda reason: self._end_pass('aborted', reason))
        self.clock_pub = self.create_publisher(Clock, CLOCK_TOPIC, qos.CLOCK_QOS)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics',
                                              qos.DIAGNOSTICS_QOS)
        self.create_service(Trigger, '~/start', self._on_start)
        self.create_service(Trigger, '~/stop', self._on_stop)
        self.create_service(SetBool, '~/pause', self._on_pause)
        self.create_timer(self.values['diagnostics_period_s'], self._publish_diagnostics)
        self.publishers_by_topic = {}
        self.playlist = None
        self.current = None
        self.clock = PlaybackClock(self.values['rate'])
        self.last_run_id = 0
        self.passes = 0
        self.done = False
        self.last_error = ''
        self.last_summary = ''
        if self.values['bag'] and self.values['start_on_launch']:
            self.start_playback()   # errors end the process (status 2), naming the file
        elif not self.values['bag']:
            self.get_logger().info('no bag given: set the parameter bag and call ~/start')

    # ---------------------------------------------------------------- starting and stopping

    def start_playback(self):
        """Check the bag the parameters name and start playing it; return a message.

        Raises
        ------
        Enm2dError
            The bag cannot be played (BagError naming the file, ParameterError).
        """
        values = current(self, PARAMS)
        values.update({spec.name: tuple(self.get_parameter(spec.name).value)
                       for spec in LIST_PARAMS})
        if not values['bag']:
            raise ParameterError('no bag given (parameter bag)')
        playlist = _Playlist(values)
        gated = bool(playlist.plan.t1_topic and values['announce_run'])
        if values['rate'] == 0.0 and not (gated and values['flow_control.consumers']):
            raise ParameterError(
                'rate 0 (as fast as possible) needs the T1 stream played with announce_run '
                'and flow_control.consumers: without acknowledgements messages would be lost')
        self.values = values
        self.playlist = playlist
        self._make_publishers(playlist)
        for note in playlist.plan.notes:
            self.get_logger().info(note)
        self.clock = PlaybackClock(values['rate'])
        if values['start_paused']:
            self.clock.pause(time.monotonic())
        self._begin_pass()
        text = (f'playing {playlist.path}: {playlist.message_count} messages on '
                f'{len(playlist.plan.topics)} topics at rate {values["rate"]:g}'
                + (' (as fast as flow control allows)' if values['rate'] == 0 else '')
                + (f'; run {self.current.run_id} of {playlist.t1_count} T1 samples for '
                   f'{list(values["flow_control.consumers"])}' if self.current.gated else '')
                + (' [paused]' if self.clock.paused else ''))
        self.get_logger().info(text)
        return text

    def _make_publishers(self, playlist):
        wanted = {playlist.plan.output[t]: (playlist.plan.msgtypes[t], playlist.qos[t])
                  for t in playlist.plan.topics}
        for topic, (publisher, key) in list(self.publishers_by_topic.items()):
            if wanted.get(topic) != key:
                self.destroy_publisher(publisher)
                del self.publishers_by_topic[topic]
        for topic, (msgtype, profile) in wanted.items():
            if topic not in self.publishers_by_topic:
                publisher = self.create_publisher(bag_topics.message_class(msgtype), topic,
                                                  profile, event_callbacks=qos.STREAM_PUB_EVENTS)
                self.publishers_by_topic[topic] = (publisher, (msgtype, profile))

    def _begin_pass(self):
        values, playlist = self.values, self.playlist
        run_id = max(time.time_ns() // 1_000_000, self.last_run_id + 1)
        self.last_run_id = run_id
        current_pass = _Pass(run_id, bool(playlist.plan.t1_topic and values['announce_run']))
        current_pass.reader = BagReader(playlist.path, recover=playlist.recover).open()
        current_pass.messages = current_pass.reader.raw_messages(playlist.plan.topics)
        self.current = current_pass
        self.passes += 1
        if current_pass.gated:
            self.source.begin(
                RunAnnouncement(run_id=run_id, state='running', n_planned=playlist.t1_count,
                                published=0, period_ns=playlist.t1_period_ns,
                                t0_ns=playlist.t1_t0_ns, source=playlist.describe()),
                values['flow_control.consumers'], values['flow_control.window'],
                values['flow_control.stall_timeout_s'], values['ready_timeout_s'])
        if not self._advance():
            raise BagError(self.last_error)

    def _end_pass(self, state, reason=''):
        current_pass = self.current
        if current_pass is None:
            return
        if current_pass.gated:
            self.source.end(state, self.playlist.t1_t0_ns, reason)
        if current_pass.reader is not None:
            current_pass.reader.close()
        self.current = None
        text = (f'pass {self.passes} {state}: {current_pass.published} messages published'
                + (f', {current_pass.t1_published} T1 samples' if current_pass.gated else '')
                + (f' ({reason})' if reason else ''))
        self.last_summary = text
        # One call site per severity: rclpy refuses a call site whose severity changes.
        if state == 'aborted':
            self.get_logger().error(text)
        else:
            self.get_logger().info(text)
        if state == 'aborted':
            self.last_error = reason

    # ---------------------------------------------------------------- the main loop

    def step(self):
        """Publish what is due and what flow control allows; return the spin timeout, s."""
        current_pass = self.current
        if current_pass is None:
            return 0.05
        now = time.monotonic()
        if current_pass.state == 'waiting':
            if current_pass.gated and not self.source.wait_ready(now):
                return 0.01
            current_pass.state = 'playing'
            if current_pass.next is not None:
                self.clock.start(current_pass.next.t_ns, now)
        if current_pass.state == 'playing':
            return self._play_some(current_pass, now)
        if not current_pass.gated or self.source.window.all_handled():
            self._pass_done()
            return 0.0
        self.source.check_stall(now)
        return 0.002

    def _play_some(self, current_pass, now):
        plan, gated, window = self.playlist.plan, current_pass.gated, self.source.window
        for _ in range(BATCH_MAX):
            message = current_pass.next
            if message is None:
                current_pass.state = 'draining'
                return 0.0
            due = self.clock.due_s(message.t_ns)
            if now < due:
                return min(max(due - now - 0.0003, 0.0), 0.05)
            is_t1 = message.topic == plan.t1_topic
            if is_t1 and gated and window.credit() <= 0:
                self.source.check_stall(now)
                return 0.001
            self._publish(current_pass, message)
            if is_t1:
                current_pass.t1_published += 1
                if gated:
                    window.on_published()
            if not self._advance():
                return 0.0
            now = time.monotonic()
        return 0.0

    def _publish(self, current_pass, message):
        if self.values['publish_clock']:
            period_ns = int(self.values['clock_period_s'] * NS_PER_S)
            if current_pass.last_clock_ns is None or \
                    message.t_ns - current_pass.last_clock_ns >= period_ns:
                clock = Clock()
                clock.clock.sec, clock.clock.nanosec = divmod(message.t_ns,
                                                              conversions.NS_PER_S)
                self.clock_pub.publish(clock)
                current_pass.last_clock_ns = message.t_ns
        publisher = self.publishers_by_topic[self.playlist.plan.output[message.topic]][0]
        publisher.publish(bytes(message.data))
        current_pass.published += 1

    def _advance(self):
        """Read the next message of the pass; False (pass aborted) on a read error."""
        current_pass = self.current
        try:
            current_pass.next = next(current_pass.messages, None)
        except BagError as error:
            self._end_pass('aborted', str(error))
            return False
        return True

    def _pass_done(self):
        self._end_pass('ended')
        if self.values['loop']:
            try:
                self._begin_pass()
            except Enm2dError as error:
                self.last_error = str(error)
                self.get_logger().error(f'cannot start the next pass: {error}')
        elif self.values['exit_at_end']:
            self.done = True

    # ---------------------------------------------------------------- callbacks

    def _on_start(self, request, response):
        if self.current is not None:
            response.success = False
            response.message = (f'already playing (pass {self.passes}); call ~/stop first')
            return response
        try:
            response.message = self.start_playback()
            response.success = True
        except Enm2dError as error:
            self.last_error = str(error)
            self.get_logger().error(f'cannot play: {error}')
            response.success, response.message = False, str(error)
        return response

    def _on_stop(self, request, response):
        if self.current is None:
            response.message = 'not playing'
        else:
            self._end_pass('aborted', 'stopped by ~/stop')
            response.message = 'stopped'
        response.success = True
        return response

    def _on_pause(self, request, response):
        now = time.monotonic()
        if request.data:
            self.clock.pause(now)
        else:
            self.clock.resume(now)
        response.success = True
        state = 'paused' if self.clock.paused else 'playing'
        response.message = state if self.current is not None else f'{state} (no playback yet)'
        return response

    def _publish_diagnostics(self):
        current_pass = self.current
        values = {'bag': self.playlist.path if self.playlist else '',
                  'state': 'idle' if current_pass is None else current_pass.state,
                  'paused': self.clock.paused, 'rate': self.values['rate'],
                  'passes': self.passes, 'last_summary': self.last_summary,
                  'last_error': self.last_error}
        if current_pass is not None:
            values.update({'run_id': current_pass.run_id if current_pass.gated else 0,
                           'published': current_pass.published,
                           'of': self.playlist.message_count,
                           't1_published': current_pass.t1_published})
            if current_pass.gated:
                values.update(self.source.diagnostics())
        level = 'ERROR' if self.last_error else 'OK'
        status = conversions.diagnostic_status(f'{NODE_NAME}: playback', level,
                                               self.last_error or values['state'], values)
        self.diag_pub.publish(conversions.diagnostic_array(
            self.get_clock().now().nanoseconds, [status]))

    # ---------------------------------------------------------------- the end

    def finish(self, signal_name):
        """Abort a pass in progress (announcing it), let the last messages land; return 0."""
        if self.current is not None:
            self._end_pass('aborted', f'player stopped ({signal_name or "shutdown"})')
        # What was published reaches its reliable subscribers before the writers go away.
        for publisher in [self.source.run_pub] + [p for p, _ in self.publishers_by_topic.values()]:
            publisher.wait_for_all_acked(Duration(seconds=1.0))
        return 0


def main(args=None):
    """Play until SIGINT/SIGTERM (or the end of a playback with exit_at_end)."""
    return run_until_stopped(Player, args, 'step')


if __name__ == '__main__':
    sys.exit(main())
