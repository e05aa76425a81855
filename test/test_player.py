"""enm2d_player: replayed T1 motion reproduces the recorded outputs; controls; bad bags.

Timing at a rate, pause and resume, stop and start, loop, remapping and /clock; truncated,
corrupted and unclosed bags refused with an error naming the file.
"""

import time

import numpy as np
import pytest
from bag_nodes import node_args

from enm2d_ros.bags.convert import jazzy_typestore, make_stamp, read_series
from enm2d_ros.bags.reader import BagReader
from enm2d_ros.bags.writer import BagWriter, make_qos

pytestmark = pytest.mark.ros
OUTPUT_TOPICS = ('/enm2d/joint_states', '/enm2d/upper_neck_wrench', '/enm2d/head_accel',
                 '/enm2d/oc_accel', '/enm2d/body_poses')
FIELDS = ('position', 'velocity', 'effort', 'force_n', 'torque_nm', 'linear_mps2',
          'angular_radps2', 'x_m', 'z_m', 'angle_rad')


def _recorder(ros_processes, tmp_path, name, **params):
    defaults = dict(output_dir=str(tmp_path), bag_name=name, exit_after_run=True,
                    discovery_period_s=0.05, end__settle_s=0.2)
    defaults.update(params)
    return ros_processes.start_python(f'recorder_{name}', node_args('recorder', **defaults))


def test_replayed_t1_motion_reproduces_the_recorded_outputs(ros_processes, ros_probe,
                                                            tmp_path):
    consumers = ['enm2d_dynamics', 'enm2d_recorder']
    dynamics = ros_processes.start_python('dynamics', node_args(
        'dynamics', model_file='models/v5b.yaml'))
    recorder = _recorder(ros_processes, tmp_path, 'original')
    generator = ros_processes.start_python('generator', node_args(
        'pulse_generator', exit_after_run=True, duration_s=0.04,
        flow_control__consumers=consumers))
    assert generator.wait(timeout_s=120) == 0, generator.output()
    assert recorder.wait(timeout_s=60) == 0, recorder.output()

    replay = _recorder(ros_processes, tmp_path, 'replay')
    player = ros_processes.start_python('player', node_args(
        'player', bag=str(tmp_path / 'original'), rate=0.0, exit_at_end=True,
        topics=['/enm2d/t1_motion'], flow_control__consumers=consumers))
    assert player.wait(timeout_s=120) == 0, player.output()
    assert replay.wait(timeout_s=60) == 0, replay.output()
    assert 'pass 1 ended: 401 messages published, 401 T1 samples' in player.output()

    with BagReader(tmp_path / 'original') as a, BagReader(tmp_path / 'replay') as b:
        runs = [m.msg.status[0].message for m in b.messages('/enm2d/run')]
        assert len(runs) == 2 and runs[0].endswith('running') and runs[1].endswith('ended')
        t1_a = [(m.t_ns, m.msg) for m in a.messages('/enm2d/t1_motion')]
        t1_b = [(m.t_ns, m.msg) for m in b.messages('/enm2d/t1_motion')]
        assert len(t1_a) == len(t1_b) == 401
        for (_, x), (_, y) in zip(t1_a, t1_b):
            assert x.header.stamp == y.header.stamp
            np.testing.assert_array_equal(x.points[0].accelerations, y.points[0].accelerations)
        for topic in OUTPUT_TOPICS:
            original, replayed = read_series(a, topic), read_series(b, topic)
            assert original.t_s.size == 401, topic
            np.testing.assert_array_equal(original.t_s, replayed.t_s, err_msg=topic)
            for field in FIELDS:
                value = getattr(original, field, None)
                if value is not None:
                    np.testing.assert_array_equal(value, getattr(replayed, field),
                                                  err_msg=f'{topic} {field}')
    ros_processes.stop(dynamics)


N_VALUES = 100
STEP_NS = 10_000_000       # 10 ms between messages: 0.99 s of bag time
T0_NS = 5_000_000_000


@pytest.fixture(scope='module')
def value_bag(tmp_path_factory):
    """Write a bag of Float64 values 10 ms apart, plus a /clock and a run topic not to replay."""
    path = tmp_path_factory.mktemp('player') / 'values'
    types = jazzy_typestore().types
    with BagWriter(path) as bag:
        bag.add_topic('/enm2d/test/value', 'std_msgs/msg/Float64', make_qos(depth=1000))
        bag.add_topic('/clock', 'rosgraph_msgs/msg/Clock', make_qos(depth=1))
        bag.add_topic('/enm2d/run', 'std_msgs/msg/Float64',
                      make_qos(durability='transient_local', depth=1))
        for k in range(N_VALUES):
            t_ns = T0_NS + k * STEP_NS
            bag.write('/enm2d/test/value', t_ns, types['std_msgs/msg/Float64'](data=float(k)))
            bag.write('/clock', t_ns, types['rosgraph_msgs/msg/Clock'](clock=make_stamp(k)))
        bag.write('/enm2d/run', T0_NS, types['std_msgs/msg/Float64'](data=-1.0))
    return path


def _call(probe, service_type, name, request, process):
    client = probe.node.create_client(service_type, name)
    probe.spin_until(client.service_is_ready, 30, what=f'service {name}', process=process)
    future = client.call_async(request)
    probe.spin_until(future.done, 30, what=f'{name} to answer', process=process)
    return future.result()


def _spin_for(probe, seconds):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        probe.executor.spin_once(timeout_sec=0.01)


def test_timing_pause_resume_stop_remap_and_clock(ros_processes, ros_probe, value_bag):
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64
    from std_srvs.srv import SetBool, Trigger

    from enm2d_ros.nodes import qos
    arrivals = []
    ros_probe.node.create_subscription(
        Float64, '/replay/value', lambda m: arrivals.append((time.monotonic(), m.data)),
        qos.STREAM_QOS)
    clocks = ros_probe.collect(Clock, '/clock', qos.STREAM_QOS)
    others = ros_probe.collect(Float64, '/enm2d/test/value', qos.STREAM_QOS)
    player = ros_processes.start_python('player', node_args(
        'player', bag=str(value_bag), rate=2.0, start_paused=True, publish_clock=True,
        remap=['/enm2d/test/value:=/replay/value']))
    ros_probe.wait_for_publisher('/replay/value', 30, process=player)
    _spin_for(ros_probe, 0.5)
    assert arrivals == [], 'a paused playback published'
    answer = _call(ros_probe, SetBool, '/enm2d_player/pause', SetBool.Request(data=False),
                   player)
    assert answer.success and answer.message == 'playing'
    ros_probe.spin_until(lambda: len(arrivals) >= 30, 30, what='30 values', process=player)
    answer = _call(ros_probe, SetBool, '/enm2d_player/pause', SetBool.Request(data=True),
                   player)
    assert answer.message == 'paused'
    _spin_for(ros_probe, 0.2)
    held = len(arrivals)
    _spin_for(ros_probe, 0.5)
    assert len(arrivals) == held < N_VALUES, 'values kept coming while paused'
    paused_at = time.monotonic()
    _call(ros_probe, SetBool, '/enm2d_player/pause', SetBool.Request(data=False), player)
    ros_probe.spin_until(lambda: len(arrivals) >= N_VALUES, 30, what='every value',
                         process=player)
    assert [v for _, v in arrivals] == [float(k) for k in range(N_VALUES)]
    # The bag's timing at rate 2: never early (0.99 s of bag time takes >= 0.495 s), and
    # the values after the pause came no earlier than the pause allows.
    span = arrivals[-1][0] - arrivals[0][0]
    assert span >= 0.9 * (N_VALUES - 1) * STEP_NS / 1e9 / 2.0
    resumed = [t for t, v in arrivals if v >= held]
    assert resumed[-1] - paused_at >= 0.9 * (N_VALUES - 1 - held) * STEP_NS / 1e9 / 2.0
    assert others == [], 'the remapped topic was also published under its own name'
    # /clock: the bag times of the values (not the bag's own /clock), non-decreasing
    stamps = [c.clock.sec * 10**9 + c.clock.nanosec for c in clocks]
    assert stamps and stamps == sorted(stamps)
    assert all(T0_NS <= s <= T0_NS + (N_VALUES - 1) * STEP_NS for s in stamps)
    answer = _call(ros_probe, Trigger, '/enm2d_player/stop', Trigger.Request(), player)
    assert answer.success
    answer = _call(ros_probe, Trigger, '/enm2d_player/start', Trigger.Request(), player)
    assert answer.success and answer.message.endswith('[paused]'), answer.message  # start_paused
    _call(ros_probe, SetBool, '/enm2d_player/pause', SetBool.Request(data=False), player)
    ros_probe.spin_until(lambda: len(arrivals) >= N_VALUES + 10, 30, what='a second pass',
                         process=player)
    answer = _call(ros_probe, Trigger, '/enm2d_player/stop', Trigger.Request(), player)
    assert answer.success and answer.message == 'stopped'
    _spin_for(ros_probe, 0.2)
    stopped = len(arrivals)
    _spin_for(ros_probe, 0.5)
    assert len(arrivals) == stopped < 2 * N_VALUES
    assert [v for _, v in arrivals[N_VALUES:]] == [float(k) for k in range(stopped - N_VALUES)]
    assert ros_processes.stop(player) == 0, player.output()
    assert player.stopped_by == 'SIGINT'


def test_loop_plays_the_bag_again(ros_processes, ros_probe, value_bag):
    from std_msgs.msg import Float64

    from enm2d_ros.nodes import qos
    values = ros_probe.collect(Float64, '/enm2d/test/value', qos.STREAM_QOS)
    from std_srvs.srv import SetBool
    player = ros_processes.start_python('player', node_args(
        'player', bag=str(value_bag), rate=20.0, loop=True, start_paused=True))
    ros_probe.wait_for_publisher('/enm2d/test/value', 30, process=player)
    _spin_for(ros_probe, 0.5)   # let the probe's subscription match before anything is sent
    _call(ros_probe, SetBool, '/enm2d_player/pause', SetBool.Request(data=False), player)
    ros_probe.spin_until(lambda: len(values) >= 2 * N_VALUES + 5, 60, what='two passes',
                         process=player)
    got = [m.data for m in values]
    assert got[:2 * N_VALUES + 5] == [float(k % N_VALUES) for k in range(2 * N_VALUES + 5)]
    assert ros_processes.stop(player) == 0, player.output()


def _broken_copies(value_bag, tmp_path):
    import shutil
    truncated = tmp_path / 'truncated'
    shutil.copytree(value_bag, truncated)
    mcap = truncated / 'values_0.mcap'
    data = mcap.read_bytes()
    mcap.write_bytes(data[:len(data) * 2 // 3])
    corrupted = tmp_path / 'corrupted'
    shutil.copytree(value_bag, corrupted)
    mcap = corrupted / 'values_0.mcap'
    data = bytearray(mcap.read_bytes())
    data[len(data) // 4] ^= 0xFF
    mcap.write_bytes(bytes(data))
    killed = tmp_path / 'killed'
    shutil.copytree(value_bag, killed)
    (killed / 'metadata.yaml').unlink()
    return truncated, corrupted, killed


def test_bad_bags_are_refused_naming_the_file(ros_processes, ros_probe, value_bag, tmp_path):
    from std_srvs.srv import SetBool, Trigger
    truncated, corrupted, killed = _broken_copies(value_bag, tmp_path)
    cases = ((truncated, r'truncated/values_0.mcap', 'truncated'),
             (corrupted, r'corrupted/values_0.mcap', 'corrupted'),
             (killed, str(killed), 'no metadata.yaml'))
    for path, names, says in cases:
        player = ros_processes.start_python(f'player_{path.name}', node_args(
            'player', bag=str(path)))
        assert player.wait(timeout_s=60) == 2, player.output()
        assert names in player.output() and says in player.output(), player.output()
    # the same through ~/start, and a bag rate 0 cannot play losslessly
    player = ros_processes.start_python('player_service', node_args(
        'player', bag=str(corrupted), start_on_launch=False))
    answer = _call(ros_probe, Trigger, '/enm2d_player/start', Trigger.Request(), player)
    assert not answer.success and 'corrupted/values_0.mcap' in answer.message
    assert ros_processes.stop(player) == 0
    player = ros_processes.start_python('player_rate0', node_args(
        'player', bag=str(value_bag), rate=0.0))
    assert player.wait(timeout_s=60) == 2
    assert 'rate 0' in player.output() and 'would be lost' in player.output()
    # recover=true plays what a killed recorder left
    from std_msgs.msg import Float64

    from enm2d_ros.nodes import qos
    values = ros_probe.collect(Float64, '/enm2d/test/value', qos.STREAM_QOS)
    player = ros_processes.start_python('player_recover', node_args(
        'player', bag=str(killed), recover=True, rate=20.0, exit_at_end=True,
        start_paused=True))
    ros_probe.wait_for_publisher('/enm2d/test/value', 30, process=player)
    _spin_for(ros_probe, 0.5)
    _call(ros_probe, SetBool, '/enm2d_player/pause', SetBool.Request(data=False), player)
    assert player.wait(timeout_s=60) == 0, player.output()
    ros_probe.spin_until(lambda: len(values) >= N_VALUES, 10, what='recovered values')
    assert [m.data for m in values] == [float(k) for k in range(N_VALUES)]


def test_a_consumers_failure_report_aborts_the_pass(ros_processes, ros_probe, tmp_path):
    """A consumer that cannot go on ('!<reason>' on /enm2d/progress) aborts the pass at once.

    Issue 13: the player ignored failure reports and waited for the stall timeout (here
    60 s, far beyond the test's wait); through nodes/run_source.py it aborts as the
    generator does, with the consumer's reason.
    """
    from diagnostic_msgs.msg import DiagnosticArray
    from std_msgs.msg import Header

    from enm2d_ros.bags.convert import t1_motion_message
    from enm2d_ros.nodes import flow_control, qos
    from enm2d_ros.nodes.run_protocol import RUN_TOPIC, RunAnnouncement
    path = tmp_path / 't1'
    with BagWriter(path) as bag:
        bag.add_topic('/enm2d/t1_motion', 'trajectory_msgs/msg/JointTrajectory',
                      make_qos(depth=1000))
        for k in range(200):
            bag.write('/enm2d/t1_motion', T0_NS + k * 1_000_000,
                      t1_motion_message(T0_NS + k * 1_000_000, [0.0] * 3, [0.0] * 3, [0.0] * 3))
    runs = []
    ros_probe.node.create_subscription(
        DiagnosticArray, RUN_TOPIC,
        lambda m: runs.extend(filter(None, [RunAnnouncement.from_msg(m)])), qos.RUN_QOS)
    progress = ros_probe.publisher(Header, flow_control.PROGRESS_TOPIC, qos.PROGRESS_QOS)
    player = ros_processes.start_python('player_failure', node_args(
        'player', bag=str(path), rate=0.0, flow_control__consumers=['fake_consumer'],
        flow_control__stall_timeout_s=60.0))
    ros_probe.spin_until(lambda: runs and runs[-1].state == 'running', 30,
                         what='the running announcement', process=player)
    run_id = runs[-1].run_id
    assert runs[-1].consumers == 'fake_consumer' and runs[-1].n_planned == 200
    ros_probe.wait_for_subscriber(flow_control.PROGRESS_TOPIC, 30, process=player)
    _spin_for(ros_probe, 0.3)   # the progress publisher matched before the first report
    start = time.monotonic()
    progress.publish(Header(frame_id=flow_control.progress_tag('fake_consumer', run_id, 0)))
    progress.publish(Header(frame_id=flow_control.progress_tag(
        'fake_consumer', run_id, 0, failure='sample 0 rejected')))
    ros_probe.spin_until(lambda: runs[-1].state != 'running', 20,
                         what='the end of the run', process=player)
    assert time.monotonic() - start < 20.0
    assert runs[-1].run_id == run_id and runs[-1].state == 'aborted', runs[-1]
    assert runs[-1].reason == 'fake_consumer cannot go on: sample 0 rejected'
    assert runs[-1].published <= 64       # the window: nothing past it without credit
    assert ros_processes.stop(player) == 0, player.output()
    assert 'pass 1 aborted' in player.output() and 'sample 0 rejected' in player.output()
