<?xml version="1.0" encoding="UTF-8" ?>
<!--
  softgrasp: the Cyclone DDS configuration for every test, the demo and CI.
  Loopback only: the loopback interface, no multicast, unicast discovery
  of peers on 127.0.0.1. Nothing leaves the host.

  Use:  CYCLONEDDS_URI=file://$PWD/config/dds/loopback.xml   (ctest sets it)
        or dds.config_file: config/dds/loopback.xml in a cell config,
        or softgrasp monitor/cmd/goal ... -\-dds-config config/dds/loopback.xml
  Cyclone DDS 0.10 (Debian 12).
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <!-- by address, not name: "lo" is not the loopback's name everywhere -->
        <NetworkInterface address="127.0.0.1" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <!-- The loopback MTU is large; keep datagrams Ethernet-sized anyway
           so test figures resemble a real cell's. -->
      <MaxMessageSize>14720B</MaxMessageSize>
    </General>
    <Discovery>
      <!-- Without multicast, discovery is unicast to these peers, on the
           ports of participant indices 0..MaxAutoParticipantIndex. Each
           process takes one index ("auto": the first free port), so this
           bounds the processes on one host (parallel ctest, the demo,
           monitors): 30. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
