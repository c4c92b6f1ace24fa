<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS 0.10 configuration of the CENTRAL host (ldst-calibration, ldst-gateway): one
  interface, unicast discovery only (no multicast: radio links and Wi-Fi often carry none).
  Cyclone expands the environment variables when it reads the file; /etc/ldst/host.env (systemd)
  or the compose file sets them:
    LDST_INTERFACE         the one interface DDS uses (e.g. eth0)
    LDST_ADDRESS           this host's address on it (peer: the other processes of this host)
    (no LDST_CENTRAL: this is the central host; tracker hosts make themselves known to it)
    LDST_MAX_PARTICIPANTS  participant indices probed on each peer (default 9: the most DDS
                           processes on one host minus one, probes and tools included)
  Discovery is a star: each tracker host sends SPDP to the central host, which answers every new
  participant directly (SPDPResponseMaxDelay); trackers need not know one another.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${LDST_INTERFACE}" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <Transport>udp</Transport>
      <!-- Routed paths (a router or a VPN between a mast and the central host) work: no
           DontRoute. A site whose hosts all share one subnet and wants DDS never to leave it
           adds <DontRoute>true</DontRoute> here (Cyclone: SO_DONTROUTE, only directly
           connected destinations; a routed peer then never matches). -->
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>${LDST_MAX_PARTICIPANTS:-9}</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="${LDST_ADDRESS}"/>
      </Peers>
      <!-- A peer that was unreachable (central host restarting, link down) is probed again
           within 5 s instead of Cyclone's default 30 s. -->
      <SPDPInterval>5s</SPDPInterval>
      <!-- A link outage shorter than 30 s loses no match: reliable writers keep what they
           publish (within their history depth) and deliver it when the link returns. -->
      <LeaseDuration>30s</LeaseDuration>
    </Discovery>
    <Internal>
      <!-- A new participant announcing itself is answered within 100 ms (default 0 ms is
           fine too; bounded so that 100 trackers starting at once do not answer in a burst). -->
      <SPDPResponseMaxDelay>100ms</SPDPResponseMaxDelay>
      <!-- Up to 4 MiB of receive buffer for bursts (a backlog after a link outage). The
           kernel grants at most net.core.rmem_max (Debian's default 208 KiB) without a word:
           the package's /usr/lib/sysctl.d/60-ldst.conf raises it to 4 MiB (deploy/README.md,
           "Host settings"). No min=: with one, a host without that sysctl (a container, a
           build machine) could not start DDS at all. -->
      <SocketReceiveBufferSize max="4MiB"/>
    </Internal>
    <Tracing>
      <Verbosity>none</Verbosity>
    </Tracing>
  </Domain>
</CycloneDDS>
