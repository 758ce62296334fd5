<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS 2.9 profile for the several-hosts test network (tools/netns-swarm): swarm_sim and
  every flight_node in its own network namespace, joined by veth pairs to one bridge.

  Test network 10.77.0.0/24 (private, used by nothing else of the project; never routed):
    10.77.0.1            simulator host (swarm_sim, swarm_run, swarm_ground)
    10.77.0.10 + ID      flight node ID, ID = 0..7
  Every address below is one of these. Each host has exactly one of them, so the white list
  (all of them, one profile for every host) leaves each participant exactly its own veth:
  never lo, never a real interface.

  - UDPv4 only, built-in transports off. No shared memory: network namespaces share /dev/shm,
    so SHM would carry the data past a cut link.
  - Unicast only: discovery goes to the initial peers below (participant indices 0..7 per
    host), and the metatraffic unicast locator 0.0.0.0 (port from the domain and index)
    expands to the white-listed interface, so no multicast locator is announced.
  - Discovery timing as the loopback default (participant_factory.cpp): announcements every
    0.5 s, lease 5 s; a link cut for longer than the lease drops the participants, and they
    find each other again within about one announcement once it is restored.
  Passed to every process of the run as its DDS profile option (dds-profile).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>swarm_netns_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>10.77.0.1</address>
          <address>10.77.0.10</address>
          <address>10.77.0.11</address>
          <address>10.77.0.12</address>
          <address>10.77.0.13</address>
          <address>10.77.0.14</address>
          <address>10.77.0.15</address>
          <address>10.77.0.16</address>
          <address>10.77.0.17</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>8</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="swarm_netns_veth" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>swarm_netns_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>5</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>0.0.0.0</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
          <locator><udpv4><address>10.77.0.1</address></udpv4></locator>
          <locator><udpv4><address>10.77.0.10</address></udpv4></locator>
          <locator><udpv4><address>10.77.0.11</address></udpv4></locator>
          <locator><udpv4><address>10.77.0.12</address></udpv4></locator>
          <locator><udpv4><address>10.77.0.13</address></udpv4></locator>
          <locator><udpv4><address>10.77.0.14</address></udpv4></locator>
          <locator><udpv4><address>10.77.0.15</address></udpv4></locator>
          <locator><udpv4><address>10.77.0.16</address></udpv4></locator>
          <locator><udpv4><address>10.77.0.17</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
