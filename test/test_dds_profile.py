"""The package's Fast DDS profile (config/dds/fastdds_localhost.xml): valid, applied, kept.

Fast DDS reports a bad profile file in its log (stdout) ("XMLPARSER Error") and goes on with its
defaults, so a typo in the file would silently bring back the 3 s announcement period.
The discovery time it buys is measured in bench/bench_network.py (section 0b), not here.
"""

import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from enm2d_ros import dds_profile
from enm2d_ros.resources import config_path

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NS = {'dds': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}
ONE_NODE = ('import rclpy; rclpy.init(); node = rclpy.create_node("profile_probe"); '
            'node.destroy_node(); rclpy.shutdown(); print("ok")')


def _create_a_node(profile):
    env = dict(os.environ, **{dds_profile.PROFILE_ENV: str(profile)})
    done = subprocess.run([sys.executable, '-c', ONE_NODE], env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, timeout=60)
    return done.returncode, done.stdout      # Fast DDS logs its XML errors on stdout


def test_profile_announces_every_200_ms_and_is_the_default_participant_profile():
    root = ET.parse(config_path(*dds_profile.PROFILE_FILE)).getroot()
    participant = root.find('dds:profiles/dds:participant', NS)
    assert participant.get('is_default_profile') == 'true'
    period = participant.find('dds:rtps/dds:builtin/dds:discovery_config/'
                              'dds:leaseAnnouncement', NS)
    seconds = int(period.find('dds:sec', NS).text) + int(period.find('dds:nanosec', NS).text) / 1e9
    assert seconds == pytest.approx(0.2)


@pytest.mark.ros
def test_fast_dds_accepts_the_profile_and_reports_a_broken_one(tmp_path):
    code, output = _create_a_node(config_path(*dds_profile.PROFILE_FILE))
    assert code == 0 and 'ok' in output and 'XMLPARSER' not in output, output
    # The check sees a bad file: the element name of Fast DDS's C++ API is not its XML tag.
    broken = tmp_path / 'broken.xml'
    text = open(config_path(*dds_profile.PROFILE_FILE), encoding='utf-8').read()
    broken.write_text(text.replace('leaseAnnouncement', 'leaseDuration_announcementperiod'),
                      encoding='utf-8')
    _code, output = _create_a_node(broken)
    assert 'XMLPARSER' in output and 'leaseDuration_announcementperiod' in output, output


def test_a_profile_file_already_set_is_kept_and_an_empty_one_replaced():
    mine = {dds_profile.PROFILE_ENV: '/etc/my_profiles.xml'}
    assert dds_profile.use_package_profile(mine) == '/etc/my_profiles.xml'
    assert mine[dds_profile.PROFILE_ENV] == '/etc/my_profiles.xml'
    for environ in ({}, {dds_profile.PROFILE_ENV: ''}):
        path = dds_profile.use_package_profile(environ)
        assert environ[dds_profile.PROFILE_ENV] == path
        assert os.path.samefile(path, os.path.join(REPO, 'config', *dds_profile.PROFILE_FILE))


def test_ros_isolated_names_the_same_variable_and_file():
    sys.path.insert(0, os.path.join(REPO, 'tools'))
    try:
        import ros_isolated
    finally:
        sys.path.pop(0)
    assert ros_isolated.DDS_PROFILE_ENV == dds_profile.PROFILE_ENV
    assert os.path.samefile(ros_isolated.DDS_PROFILE,
                            os.path.join(REPO, 'config', *dds_profile.PROFILE_FILE))
    env = ros_isolated.isolated_environment(7, base={})
    assert env[dds_profile.PROFILE_ENV] == ros_isolated.DDS_PROFILE


def test_a_missing_profile_file_leaves_the_defaults_and_says_so(monkeypatch, capsys):
    monkeypatch.setattr(dds_profile, 'PROFILE_FILE', ('dds', 'no_such_profile.xml'))
    environ = {}
    assert dds_profile.use_package_profile(environ) is None
    assert dds_profile.PROFILE_ENV not in environ
    assert 'no_such_profile.xml' in capsys.readouterr().err
