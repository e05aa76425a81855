#!/usr/bin/env python3
"""Run one command with ROS 2 traffic kept on this machine and cleaned up afterwards.

Used by ``make demo``, ``make test`` and ``make bench``. For the duration of the command it

* sets ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (no DDS packet leaves loopback),
* reserves a ``ROS_DOMAIN_ID`` that no other run on the machine holds
  (``domain_coordinator``: a bound TCP port per domain id, released on exit),
* points ``ROS_LOG_DIR`` into the build area unless it is already set,
* pins ``RMW_IMPLEMENTATION=rmw_fastrtps_cpp`` (the only RMW installed),
* points Fast DDS at config/dds/fastdds_localhost.xml unless a profile file is set
  (participant announcements every 200 ms: a late node matches the others at once),

and afterwards removes the Fast DDS shared-memory segments and ports that no live process
uses any more (``fastdds shm clean``), so a killed node leaves nothing behind.

Usage: ``python tools/ros_isolated.py -- COMMAND [ARGS...]``; exits with the command's status.
"""

import os
import signal
import subprocess
import sys

import domain_coordinator

DDS_PROFILE_ENV = 'FASTRTPS_DEFAULT_PROFILES_FILE'   # = enm2d_ros.dds_profile.PROFILE_ENV
DDS_PROFILE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                           'config', 'dds', 'fastdds_localhost.xml')


def isolated_environment(domain_id, base=None):
    """Return a copy of ``base`` (default: os.environ) with the isolation settings applied."""
    env = dict(os.environ if base is None else base)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['RMW_IMPLEMENTATION'] = 'rmw_fastrtps_cpp'
    env.setdefault('ROS_LOG_DIR', os.path.join(os.getcwd(), 'build', 'ros_log'))
    # the nodes set it themselves (enm2d_ros/dds_profile.py); the tests' and benchmarks' own
    # probes need it too (config/dds/fastdds_localhost.xml says why)
    env.setdefault(DDS_PROFILE_ENV, DDS_PROFILE)
    return env


def clean_shared_memory():
    """Remove Fast DDS shared-memory segments no live process holds; return the tool's text."""
    fastdds = os.path.join(os.path.dirname(sys.executable), 'fastdds')
    if not os.path.exists(fastdds):
        return 'fastdds tool not found next to %s; nothing cleaned' % sys.executable
    done = subprocess.run([fastdds, 'shm', 'clean'], capture_output=True, text=True,
                          timeout=60, check=False)
    return done.stdout + done.stderr


def _raise_interrupt(_signum, _frame):
    raise KeyboardInterrupt


def main(argv=None):
    """Run the command after ``--`` under the isolation settings."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ['--']:
        argv = argv[1:]
    if not argv:
        print('usage: ros_isolated.py -- COMMAND [ARGS...]', file=sys.stderr)
        return 2
    with domain_coordinator.domain_id() as domain_id:
        env = isolated_environment(domain_id)
        os.makedirs(env['ROS_LOG_DIR'], exist_ok=True)
        print(f'[ros_isolated] ROS_DOMAIN_ID={domain_id} '
              'ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST', file=sys.stderr, flush=True)
        try:
            child = subprocess.Popen(argv, env=env)
        except OSError as error:
            # Caught here: domain_coordinator's context manager would swallow an OSError
            # raised in its body and fail with an unrelated RuntimeError.
            print(f'[ros_isolated] cannot run {argv[0]}: {error}', file=sys.stderr)
            return 127
        # SIGTERM (e.g. from `timeout`) is passed on like Ctrl-C: the child must not outlive us.
        previous = signal.signal(signal.SIGTERM, _raise_interrupt)
        try:
            returncode = child.wait()
        except KeyboardInterrupt:
            child.send_signal(signal.SIGINT)
            try:
                returncode = child.wait(timeout=20)
            except subprocess.TimeoutExpired:
                child.kill()
                returncode = child.wait()
        finally:
            signal.signal(signal.SIGTERM, previous)
            report = clean_shared_memory()
    zombies = [line for line in report.splitlines() if 'zombie' in line]
    if zombies:
        print('[ros_isolated] ' + '; '.join(zombies), file=sys.stderr)
    return returncode


if __name__ == '__main__':
    sys.exit(main())
