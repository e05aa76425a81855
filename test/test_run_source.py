"""nodes/run_source.py without a ROS graph: what aborts a run, with which reason, and when.

A stand-in node records what RunSource publishes and logs; the progress subscription's
callback is called directly with Headers as consumers send them (flow_control.progress_tag).
The networked cases are test_network.py, test_closed_loop_network.py (generator) and
test_player.py (player).
"""

import types

from std_msgs.msg import Header

from enm2d_ros.nodes import flow_control
from enm2d_ros.nodes.run_protocol import RunAnnouncement
from enm2d_ros.nodes.run_source import RunSource

CONSUMERS = ('enm2d_dynamics', 'enm2d_criteria')


class _FakeNode:
    """What RunSource asks of a node: a publisher, a subscription and a logger."""

    def __init__(self):
        self.published, self.logged, self.on_progress = [], [], None

    def create_publisher(self, _type, _topic, _qos):
        return types.SimpleNamespace(publish=self.published.append)

    def create_subscription(self, _type, _topic, callback, _qos):
        self.on_progress = callback

    def get_logger(self):
        return types.SimpleNamespace(info=self.logged.append)

    def announcements(self):
        return [RunAnnouncement.from_msg(msg) for msg in self.published]


def _source(ready_timeout_s=10.0, stall_timeout_s=5.0):
    node, aborts = _FakeNode(), []

    def abort(reason):
        aborts.append(reason)
        source.end('aborted', 0, reason)

    source = RunSource(node, abort)
    source.begin(RunAnnouncement(run_id=3, state='', n_planned=100, published=0,
                                 period_ns=1_000_000, t0_ns=0, source='test'),
                 CONSUMERS, 8, stall_timeout_s, ready_timeout_s)
    return node, source, aborts


def _report(node, name, handled, run_id=3, failure=''):
    node.on_progress(Header(frame_id=flow_control.progress_tag(name, run_id, handled,
                                                               failure=failure)))


def test_begin_announces_running_with_the_consumers_and_end_the_published_count():
    node, source, aborts = _source()
    running = node.announcements()[-1]
    assert (running.state, running.consumers, running.published) == \
        ('running', 'enm2d_dynamics,enm2d_criteria', 0)
    for name in CONSUMERS:
        _report(node, name, 0)
    assert source.wait_ready(source.created_wall_s + 0.1)
    for _ in range(5):
        source.window.on_published()
    source.end('ended', 0)
    assert not source.active and aborts == []
    ended = node.announcements()[-1]
    assert (ended.run_id, ended.state, ended.published) == (3, 'ended', 5)


def test_not_ready_after_the_timeout_aborts_naming_the_missing_consumer_and_subscriptions():
    node, source, aborts = _source(ready_timeout_s=10.0)
    _report(node, 'enm2d_dynamics', 0)
    _report(node, 'enm2d_dynamics', 0, run_id=2)        # an earlier run: ignored
    t0 = source.created_wall_s
    assert not source.wait_ready(t0 + 1.0, matched=1, topic='/enm2d/t1_motion')
    assert aborts == []
    assert "waiting for ['enm2d_criteria'] (1 matched subscriptions of /enm2d/t1_motion; " \
           "2 progress messages received, 1 for another run or node, last " \
           "'enm2d_dynamics:2:0')" in node.logged[-1]
    assert not source.wait_ready(t0 + 10.5, matched=1, topic='/enm2d/t1_motion')
    assert aborts == ["consumers not ready after 10 s: ['enm2d_criteria'] not reporting, "
                      '1 subscriptions of /enm2d/t1_motion matched']
    assert node.announcements()[-1].state == 'aborted'
    assert source.diagnostics()['progress_ignored'] == 1


def test_ready_waits_for_the_matched_subscriptions_too():
    node, source, _aborts = _source()
    for name in CONSUMERS:
        _report(node, name, 0)
    now = source.created_wall_s + 0.1
    assert not source.wait_ready(now, matched=1, topic='/t')
    assert source.wait_ready(now, matched=2, topic='/t') and source.wait_ready(now)


def test_only_advancing_progress_holds_off_the_stall():
    node, source, aborts = _source(stall_timeout_s=5.0)
    for name in CONSUMERS:
        _report(node, name, 0)
    t0 = source.created_wall_s
    assert source.wait_ready(t0)
    source.window.on_published()
    source.check_stall(t0 + 4.0)
    assert aborts == []
    _report(node, 'enm2d_dynamics', 0)     # a repeat: no progress
    source.check_stall(t0 + 5.5)
    assert aborts == ["no progress for 5 s; samples handled: {'enm2d_dynamics': 0, "
                      "'enm2d_criteria': 0} of 1 published"]


def test_a_consumers_failure_aborts_the_run_with_its_reason_once():
    node, source, aborts = _source()
    _report(node, 'enm2d_dynamics', 0, failure='simulation stopped at t = 0.1 s')
    assert aborts == ['enm2d_dynamics cannot go on: simulation stopped at t = 0.1 s']
    assert node.announcements()[-1].reason == aborts[0]
    _report(node, 'enm2d_dynamics', 0, failure='simulation stopped at t = 0.1 s')
    _report(node, 'someone_else', 0, failure='not a consumer')
    assert len(aborts) == 1                 # no run active any more: nothing to abort
