"""A node's side of the run protocol, once: announcements, ready, progress, the run's end.

A consumer of the sample stream (nodes/run_protocol.py, nodes/flow_control.py) learns each
run from ``/enm2d/run``, reports ready on ``/enm2d/progress`` once its own subscriptions
are matched, reports every ``every_n`` handled samples (a timer re-sends the latest
report, so the tail of a run never stalls the generator), and knows when its run is over:
every planned sample handled, or the generator's 'ended'/'aborted' with every published
sample handled. A node that cannot go on reports the reason with :meth:`fail`; the
generator aborts the run with it.

Used by the dynamics, the criteria node, the loop participant
(nodes/active_head_restraint.py) and the recorder (whose ``ready`` follows the other
consumers' topics, and which records before, across and after runs; it turns reporting off
with :attr:`RunConsumer.enabled` when it is not a flow-control consumer).
"""

import dataclasses

from diagnostic_msgs.msg import DiagnosticArray
from std_msgs.msg import Header

from enm2d_ros.nodes import conversions, flow_control, qos
from enm2d_ros.nodes.run_protocol import RUN_TOPIC, RunAnnouncement

ACK_PERIOD_S = 0.05
"""How often the latest progress is re-sent (a lost report never stalls a run)."""


class RunConsumer:
    """Take part in runs as a flow-control consumer named ``node_name``.

    Parameters
    ----------
    node : rclpy.node.Node
        The node whose publishers, subscriptions and timer these are.
    node_name : str
        The name the generator's consumer list uses.
    on_start : callable(RunAnnouncement)
        Called when a new run begins (reset the node's state there).
    on_end : callable(RunAnnouncement), optional
        Called once when the run is over (the final announcement or the completed count).
    ready : callable() -> bool, optional
        True once the node can take samples without losing any (its subscriptions and
        publishers matched); the first report waits for it.
    every_n : int
        Report progress every this many handled samples.
    count_all : bool
        True: an aborted run is over only once every sample published before the abort is
        handled too, as an ended one (a sample consumer: nothing in flight is left
        unaccounted). False: it is over at the announcement (a node that does not count T1
        samples, such as a loop participant answering states).
    end_on_count : bool
        True: the run is over once ``n_planned`` samples are handled, even before the
        generator's 'ended' arrives. False: only at the announcement (the recorder, which
        records the announcement itself).
    on_progress : callable(node name, handled, failure reason), optional
        Called for every progress report of the current run by any node (this one's
        included), with the reason ('' = none) when that node cannot go on: how a node
        learns that the dynamics it follows failed, from the run protocol itself.
    """

    def __init__(self, node, node_name, on_start, on_end=None, ready=None, every_n=16,
                 count_all=False, on_progress=None, end_on_count=True):
        self.node = node
        self.count_all = count_all
        self.end_on_count = end_on_count
        self.on_start = on_start
        self.on_end = on_end
        self.ready = ready or (lambda: True)
        self.reporter = flow_control.ProgressReporter(node_name, every_n=every_n)
        # False: take part in runs without publishing progress (not a flow-control
        # consumer; the generator does not wait for this node)
        self.enabled = True
        self.run = None
        self.ended = None
        self.over = False
        self.progress_pub = node.create_publisher(Header, flow_control.PROGRESS_TOPIC,
                                                  qos.PROGRESS_QOS)
        node.create_subscription(DiagnosticArray, RUN_TOPIC, self._on_run, qos.RUN_QOS)
        self.on_progress = on_progress
        if on_progress is not None:
            node.create_subscription(Header, flow_control.PROGRESS_TOPIC, self._on_progress,
                                     qos.PROGRESS_QOS)
        node.create_timer(ACK_PERIOD_S, self.ack)

    @property
    def active(self):
        """True while a run is announced and not over."""
        return self.run is not None and not self.over

    def _on_run(self, msg):
        announcement = RunAnnouncement.from_msg(msg)
        if announcement is None:
            return
        if self.run is None or announcement.run_id != self.run.run_id:
            if announcement.state != 'running':
                return
            self.run, self.ended, self.over = announcement, None, False
            self.reporter.start_run(announcement.run_id)
            self.on_start(announcement)
            self.ack()
        elif announcement.state in ('ended', 'aborted'):
            self.ended = announcement
        self._check_end()

    def _on_progress(self, msg):
        parsed = flow_control.parse_progress_tag(msg.frame_id)
        if parsed is None or self.run is None or parsed[1] != self.run.run_id:
            return
        self.on_progress(parsed[0], parsed[2], flow_control.split_failure(msg.frame_id)[1])

    def handled(self, stamp_ns):
        """Count one handled sample of the current run (report when due, check the end)."""
        if self.reporter.handled_sample(stamp_ns):
            self.ack()
        self._check_end()

    def fail(self, reason):
        """Report that this node cannot go on with the run: the generator aborts it."""
        self.reporter.failure = reason
        self.ack()

    def ack(self):
        """Publish the latest progress (the first, 'ready', only once :attr:`ready` holds)."""
        reporter = self.reporter
        if not self.enabled or not reporter.active():
            return
        if reporter.handled == 0 and not reporter.failure and not self.ready():
            return
        self.progress_pub.publish(conversions.header(reporter.last_ns, reporter.tag()))
        reporter.sent()

    def _check_end(self):
        if self.run is None or self.over:
            return
        handled = self.reporter.handled
        if self.ended is None and self.end_on_count and handled >= self.run.n_planned:
            self.ended = dataclasses.replace(self.run, state='ended',
                                             published=self.run.n_planned)
        if self.ended is None or (handled < self.ended.published
                                  and (self.count_all or self.ended.state == 'ended')):
            return
        self.over = True
        self.ack()
        if self.on_end is not None:
            self.on_end(self.ended)
