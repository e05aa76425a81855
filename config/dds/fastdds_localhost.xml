<?xml version="1.0" encoding="UTF-8" ?>
<!--
  enm2d_ros: the Fast DDS participant profile every enm2d_ros process uses by default
  (nodes/spinning.py and tools/ros_isolated.py set FASTRTPS_DEFAULT_PROFILES_FILE to this
  file unless it is already set; Fast DDS 2.14, the version of ROS 2 Jazzy's wheels, reads
  that variable).

  Why: a participant learns of one started before it only when that one announces itself
  again. Fast DDS sends 5 initial announcements 100 ms apart, then one every
  leaseDuration_announcementperiod, 3 s by default (Fast DDS API reference, class
  eprosima::fastrtps::rtps::DiscoverySettings, Fast DDS 2.x; XML tag leaseAnnouncement).
  A node started more than ~0.5 s after another therefore waited up to 3 s to match it:
  measured here, a subscriber started 1.5 s after a latched publisher matched it 1.9-2.8 s
  after its node was created in 8 of 8 tries with the default, 0.01-0.23 s with 200 ms
  (docs/nodes.md "Discovery"). On loopback a participant announcement every 200 ms to the
  few local participants costs nothing measurable; the lease (20 s by default) is unchanged.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="enm2d_localhost_participant" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>200000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
