<?xml version="1.0" encoding="UTF-8" ?>
<!--
  softgrasp: an EXAMPLE Cyclone DDS configuration for a production robot
  cell. Copy it, then change the interface and the peer list to the cell's
  network. Select it with dds.config_file in the cell config (or
  CYCLONEDDS_URI for the CLI tools). Cyclone DDS 0.10.

  Layout assumed: the cell controller (softgraspd, the drivers) and one or
  more operator stations (softgrasp monitor / cmd / goal, recorders) on a
  dedicated, switched cell network 10.20.0.0/24, no routers in between.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <!-- The cell network NIC only; never the site / office network.
             Name it by address so a renamed NIC does not silently pick
             another one. -->
        <NetworkInterface address="10.20.0.10" multicast="false"/>
      </Interfaces>
      <!-- Unicast only: many plant networks filter or flood multicast, and
           a fixed peer list makes discovery deterministic and auditable. -->
      <AllowMulticast>false</AllowMulticast>
      <!-- Do not let the OS route DDS traffic off the cell subnet. -->
      <DontRoute>true</DontRoute>
      <MaxMessageSize>14720B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- Processes per host: the daemon, camera, arm drivers, a few tools. -->
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>   <!-- this host's own processes -->
        <Peer address="10.20.0.10"/>  <!-- cell controller -->
        <Peer address="10.20.0.21"/>  <!-- operator station 1 -->
        <Peer address="10.20.0.22"/>  <!-- operator station 2 / recorder -->
      </Peers>
      <!-- Domain separation: give each cell its own domain id (cell config
           dds.domain_id) so two cells on one network never match. -->
    </Discovery>
    <Internal>
      <!-- The daemon's state topic is best-effort and periodic; a larger
           socket receive buffer absorbs bursts on a loaded operator PC. -->
      <SocketReceiveBufferSize min="1MB"/>
    </Internal>
    <!-- For diagnosing discovery in the field (off in normal operation):
    <Tracing>
      <Verbosity>config</Verbosity>
      <OutputFile>/var/log/softgrasp/cyclonedds.log</OutputFile>
    </Tracing>
    -->
  </Domain>
</CycloneDDS>
