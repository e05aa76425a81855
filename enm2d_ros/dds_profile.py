"""The package's Fast DDS profile: participants announce themselves every 200 ms.

``config/dds/fastdds_localhost.xml`` (the file gives the reason and its source) makes a
participant repeat its discovery announcement every 200 ms instead of every 3 s, so a node
started later than the others matches them within a fraction of a second instead of
waiting up to 3 s (docs/nodes.md "Discovery"). Every enm2d_ros node applies it before rclpy
starts (nodes/spinning.py), as tools/ros_isolated.py does for tests and benchmarks; a
profile file the user has set already is kept. No ROS import here.
"""

import os
import sys

from enm2d_ros.core.errors import ParameterError
from enm2d_ros.resources import config_path

PROFILE_ENV = 'FASTRTPS_DEFAULT_PROFILES_FILE'
"""The variable Fast DDS 2.14 (the version of ROS 2 Jazzy's wheels) reads its XML profiles
from (Fast DDS 3 reads FASTDDS_DEFAULT_PROFILES_FILE)."""

PROFILE_FILE = ('dds', 'fastdds_localhost.xml')
"""The profile, under config/."""


def use_package_profile(environ=None):
    """Point Fast DDS at the package's profile unless a profile file is already set.

    Parameters
    ----------
    environ : dict, optional
        The environment to change (default: this process's, read by Fast DDS when rclpy
        creates its first participant, so call this before ``rclpy.init``).

    Returns
    -------
    str or None
        The profile file in effect; None when the package's file is not installed (a broken
        install: the node still runs, on Fast DDS's defaults, and a warning says so on
        stderr; a speed-up is not worth refusing to start for).
    """
    environ = os.environ if environ is None else environ
    if environ.get(PROFILE_ENV):
        return environ[PROFILE_ENV]
    try:
        path = config_path(*PROFILE_FILE)
    except ParameterError as error:
        print(f'enm2d_ros: Fast DDS discovery defaults in use (3 s announcements): {error}',
              file=sys.stderr, flush=True)
        return None
    environ[PROFILE_ENV] = path
    return path
