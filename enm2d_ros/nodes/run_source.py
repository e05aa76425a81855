"""A source's side of the run protocol, once: announcements, readiness, progress, stalls.

The counterpart of nodes/run_consumer.py for the nodes that publish the sample stream (the
pulse generator, the player): it announces each run on ``/enm2d/run``
(nodes/run_protocol.py), takes every consumer's progress from ``/enm2d/progress`` into a
:class:`flow_control.CreditWindow`, and aborts a run, through the node's own ``abort``, when

* its consumers have not all reported ready after ``ready_timeout_s``,
* no consumer advanced for ``stall_timeout_s`` while samples are pending, or
* a consumer reports that it cannot go on (a progress tag ending ``'!<reason>'``,
  :meth:`RunConsumer.fail <enm2d_ros.nodes.run_consumer.RunConsumer.fail>`).

Why one helper: both sources must answer consumers alike (the player ignored failure
reports and waited for the stall timeout while the generator aborted at once). What stays
in the node is what is its own: what the samples are, the pacing, when a run ends, and
what aborting stops (the generator's pace timer, the player's bag reader).
"""

import dataclasses
import math
import time

from diagnostic_msgs.msg import DiagnosticArray
from std_msgs.msg import Header

from enm2d_ros.nodes import flow_control, qos
from enm2d_ros.nodes.run_protocol import RUN_TOPIC

WAIT_LOG_PERIOD_S = 5.0
"""How often a run still waiting for its consumers says whom it waits for."""


class RunSource:
    """Announce runs and gate the stream by the consumers' progress, for ``node``.

    Parameters
    ----------
    node : rclpy.node.Node
        The node whose publisher and subscription these are.
    abort : callable(str)
        The node's way to end the current run early with a reason (it stops what is its
        own, then calls :meth:`end` with 'aborted'). Called from :meth:`wait_ready`,
        :meth:`check_stall` and on a consumer's failure report.
    """

    def __init__(self, node, abort):
        self.node = node
        self.abort = abort
        self.run_pub = node.create_publisher(DiagnosticArray, RUN_TOPIC, qos.RUN_QOS)
        node.create_subscription(Header, flow_control.PROGRESS_TOPIC, self._on_progress,
                                 qos.PROGRESS_QOS)
        self.window = flow_control.CreditWindow((), 1)
        self.run = None
        self.stall_timeout_s = math.inf
        self.ready_timeout_s = math.inf
        self.created_wall_s = 0.0
        self.last_progress_wall_s = 0.0
        self.last_wait_log_wall_s = -math.inf
        self.progress_received = 0
        self.progress_ignored = 0
        self.last_ignored_progress = ''

    @property
    def active(self):
        """True from :meth:`begin` to :meth:`end`."""
        return self.run is not None

    def begin(self, announcement, consumers, window, stall_timeout_s, ready_timeout_s):
        """Start the run ``announcement`` describes: gate it by ``consumers``, announce it.

        ``announcement`` is a RunAnnouncement; its state, published count and consumers
        are set here. ``window``: most samples in flight beyond the slowest consumer.
        The announcement is stamped with the run's first sample time (``t0_ns``).
        """
        self.window = flow_control.CreditWindow(consumers, window)
        self.window.reset(announcement.run_id)
        self.run = dataclasses.replace(announcement, state='running', published=0,
                                       reason='', consumers=','.join(self.window.consumers))
        self.stall_timeout_s = stall_timeout_s
        self.ready_timeout_s = ready_timeout_s
        self.created_wall_s = self.last_progress_wall_s = time.monotonic()
        self.run_pub.publish(self.run.to_msg(self.run.t0_ns))

    def end(self, state, stamp_ns, reason=''):
        """Announce the current run ``state`` ('ended' or 'aborted'); then no run is active.

        The final published count is the window's (every sample the node published went
        through :meth:`CreditWindow.on_published`).
        """
        if self.run is None:
            return
        final = dataclasses.replace(self.run, state=state, published=self.window.published,
                                    reason=reason)
        self.run = None
        self.run_pub.publish(final.to_msg(stamp_ns))

    def wait_ready(self, now_s, matched=None, topic=''):
        """Return True once every consumer has reported ready (the stall clock starts then).

        ``matched``: the subscriptions of the node's sample publisher on ``topic``, when
        they must be as many as the consumers too (None: not checked). While not ready, say
        every 5 s whom the run waits for, and abort it after ``ready_timeout_s``.
        """
        consumers = self.window.consumers
        if self.window.ready() and (matched is None or matched >= len(consumers)):
            self.last_progress_wall_s = now_s
            return True
        subscriptions = '' if matched is None else \
            f'{matched} matched subscriptions of {topic}; '
        if now_s - self.last_wait_log_wall_s > WAIT_LOG_PERIOD_S:
            self.last_wait_log_wall_s = now_s
            self.node.get_logger().info(
                f'run {self.run.run_id}: waiting for {self.window.missing()} '
                f'({subscriptions}{self.progress_received} progress messages received, '
                f'{self.progress_ignored} for another run or node, last '
                f'{self.last_ignored_progress!r})')
        if now_s - self.created_wall_s > self.ready_timeout_s:
            matched_text = '' if matched is None else \
                f', {matched} subscriptions of {topic} matched'
            self.abort(f'consumers not ready after {self.ready_timeout_s:g} s: '
                       f'{self.window.missing()} not reporting{matched_text}')
        return False

    def check_stall(self, now_s):
        """Abort the run if no consumer advanced for ``stall_timeout_s``."""
        if self.run is not None and now_s - self.last_progress_wall_s > self.stall_timeout_s:
            self.abort(f'no progress for {self.stall_timeout_s:g} s; samples handled: '
                       f'{self.window.handled()} of {self.window.published} published')

    def diagnostics(self):
        """Return the flow-control key-values of the node's /diagnostics for this run."""
        values = {'in_flight': self.window.in_flight(), 'window': self.window.window,
                  'progress_received': self.progress_received,
                  'progress_ignored': self.progress_ignored}
        values.update({f'handled.{k}': v for k, v in self.window.handled().items()})
        return values

    def _on_progress(self, msg):
        self.progress_received += 1
        failure = self.window.failure(msg.frame_id)
        if failure is not None and self.run is not None:
            self.abort(f'{failure[0]} cannot go on: {failure[1]}')
            return
        outcome = self.window.on_progress(msg.frame_id)
        if outcome == 'advanced':
            self.last_progress_wall_s = time.monotonic()
        elif outcome == 'ignored':
            self.progress_ignored += 1
            self.last_ignored_progress = msg.frame_id
