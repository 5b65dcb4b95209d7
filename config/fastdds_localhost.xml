<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profile that keeps every participant of this project on this machine: UDPv4 only on
  127.0.0.1 plus shared memory, and no built-in transports (which would bind every interface).
  env.sh points FASTRTPS_DEFAULT_PROFILES_FILE here; to talk to other machines, see README.md.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>lff_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>lff_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="lff_loopback_participant" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <!-- A participant that dies without saying goodbye (a killed node) leaves the graph
                 after 3 s instead of Fast DDS's default 20 s, so its peers notice quickly. -->
            <leaseDuration><sec>3</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
        <userTransports>
          <transport_id>lff_udp_loopback</transport_id>
          <transport_id>lff_shm</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
