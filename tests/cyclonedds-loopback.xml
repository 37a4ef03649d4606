<?xml version="1.0" encoding="UTF-8"?>
<!-- SPDX-License-Identifier: MIT -->
<!--
  Cyclone DDS for the ROS 2 tests: discovery over loopback unicast, no
  multicast (which a sandbox or a CI container's loopback may not carry).
  Every participant on this machine finds the others by sending to the
  unicast discovery ports of participant indices 0..29 on 127.0.0.1.
  CTest sets CYCLONEDDS_URI to this file (tests/CMakeLists.txt).
-->
<CycloneDDS>
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>29</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
