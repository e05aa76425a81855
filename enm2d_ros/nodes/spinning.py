"""Spinning a node: one executor, spin_once in a loop, clean exit on Ctrl-C.

MultiThreadedExecutor sometimes stops a timer for good (ros2-notes), and shutting an
executor down while ``spin()`` runs in another thread raises; so every node of the network
runs this loop: a node may offer a ``step()`` method (called between spins; it returns the
spin timeout in s) and a ``done`` flag (set it to end the process with status 0).

The executor is rclpy's EventsExecutor (``rclpy.experimental``, C++ event queue and timers)
unless ``ENM2D_EXECUTOR=single`` asks for the SingleThreadedExecutor. Measured on the 2-core
machine (bench/bench_network.py, README): at real-time factor 1.0 and 1 kHz the three nodes
use about 2.5 times less CPU on it, and 0 to 5 of 3,010 samples miss their deadline against
36 to 119 with the SingleThreadedExecutor, which rebuilds its wait set in Python for every
callback. Every network test passes on both (test_network.py runs on each). The recorder
and the player always spin a SingleThreadedExecutor (nodes/clean_exit.py).
"""

import faulthandler
import os
import signal
import sys
import threading

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from enm2d_ros.core.errors import Enm2dError
from enm2d_ros.dds_profile import use_package_profile

EXECUTORS = ('events', 'single')
"""Values of ``ENM2D_EXECUTOR``; the first is the default."""


def make_executor():
    """Return the executor ``ENM2D_EXECUTOR`` names (module docstring; default events)."""
    choice = os.environ.get('ENM2D_EXECUTOR', '') or EXECUTORS[0]
    if choice == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    if choice == 'single':
        return SingleThreadedExecutor()
    raise Enm2dError(f'ENM2D_EXECUTOR={choice!r}: expected one of {", ".join(EXECUTORS)}')


def spin_node(node, executor, step=None):
    """Spin ``node`` on ``executor`` until it is done or the context ends.

    ``step``: the node's ``step()``, called between spins, returns the spin timeout in s
    (default 0.05 s). The caller shuts the executor down (``run_node``: under the teardown
    guard, since the EventsExecutor's shutdown is C++ code a hang there would not leave).
    """
    executor.add_node(node)
    try:
        while rclpy.ok() and not getattr(node, 'done', False):
            timeout = step() if step is not None else 0.05
            executor.spin_once(timeout_sec=timeout)
    finally:
        executor.remove_node(node)


TEARDOWN_GRACE_S = 5.0
"""The longest a node's teardown (destroying its DDS entities, rclpy's shutdown) may take
before the process ends anyway with its status."""


def end_process_after(status, delay_s=TEARDOWN_GRACE_S):
    """End the process with ``status`` if it is still alive ``delay_s`` from now.

    Armed once a node's work is over (its run ended, its ``finish`` done, or its
    constructor refused the parameters and printed why). Teardown was seen not to finish
    twice: a half-built node under load in CI (hung for more than 60 s after its error),
    and a criteria node spinning in C after its report was written (10 min). Nothing is
    lost by ending there: the results are out, the bag (recorder) is closed.
    """
    timer = threading.Timer(delay_s, os._exit, args=(status,))
    timer.daemon = True
    timer.start()


STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
"""The signals that end a node; both end it with status 0."""


def run_node(node_class, args=None, stepper_name=None, *, executor_class=None, finish=False):
    """Create ``node_class``, spin it, and shut down cleanly; return the exit status.

    rclpy is initialised without its signal handlers. Its own SIGINT handler shuts the
    context down at once, wherever the executor is: rclpy Jazzy's EventsExecutor was seen
    (once, in .ci/run) to fail in ``spin_once`` on an event it was dispatching at that moment
    ("RuntimeError: Unable to convert call argument '0' to Python object"), and a node whose
    constructor still ran failed on its next log. Here SIGINT and SIGTERM set the node's
    ``done`` flag once the node exists (the loop ends within one spin timeout, 0.05 s at
    most for every node here); before that they raise KeyboardInterrupt (a constructor
    compiling kernels is stopped where it is, not minutes later) unless ``finish``.

    ``executor_class``: the executor to spin, made once rclpy is initialised (default
    :func:`make_executor`'s). ``finish``: the node
    has ``finish(signal_name)`` (None after a normal end), called while the context is still
    up, whose return value, if any, is the exit status (nodes/clean_exit.py); a signal during
    its constructor then lets the constructor end and the node finish at once. The status is
    0 after a signal or a normal end, 2 when the node refused its parameters or its input at
    start-up (the message is printed).
    """
    # `kill -USR1 <pid>` prints every thread's Python stack to stderr (a stuck node's log).
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    use_package_profile()      # before the first participant: Fast DDS reads it then
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    state = {'node': None, 'signal': None}

    def on_signal(signum, _frame):
        state['signal'] = signal.Signals(signum).name
        if state['node'] is not None:
            state['node'].done = True
        elif not finish:
            raise KeyboardInterrupt(state['signal'])

    previous = {sig: signal.signal(sig, on_signal) for sig in STOP_SIGNALS}
    node = None
    executor = None
    status = 0
    try:
        node = node_class()
        state['node'] = node
        if state['signal'] is not None:
            node.done = True
        executor = make_executor() if executor_class is None else executor_class()
        spin_node(node, executor, getattr(node, stepper_name) if stepper_name else None)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Enm2dError as error:
        print(f'{node_class.__name__}: {type(error).__name__}: {error}', file=sys.stderr,
              flush=True)
        status = 2
    finally:
        try:
            if node is not None and finish:
                status = node.finish(state['signal']) or status     # e.g. a bag closed
            # What the node had to do is done; the rest is teardown, which must not keep
            # the process: a node was seen at 100 % CPU for 10 min after its run had ended
            # and its report was written, deaf to SIGINT and SIGTERM (stuck in C code).
            end_process_after(status)
            if executor is not None:
                executor.shutdown()
            if node is not None:
                node.destroy_node()
        finally:
            if rclpy.ok():
                rclpy.shutdown()
            for sig, handler in previous.items():
                signal.signal(sig, handler)
    return status
