<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS XML profiles for confgate nodes (node.profiles / node.participant_profile).
     confgate_udp_only: UDPv4 only, what ROS 2 nodes and other DDS vendors can reach.
     confgate_shm_udp:  shared memory between confgate processes on one host, UDPv4 beyond.
     Both shorten the participant lease to 2 s (Fast DDS default: 20 s). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>confgate_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>confgate_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="confgate_udp_only">
      <rtps>
        <userTransports>
          <transport_id>confgate_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>2</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <participant profile_name="confgate_shm_udp">
      <rtps>
        <userTransports>
          <transport_id>confgate_shm</transport_id>
          <transport_id>confgate_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>2</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
