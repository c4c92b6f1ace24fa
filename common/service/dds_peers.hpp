#pragma once
// The unicast peers of a host's DDS configuration resolved before DDS starts. Cyclone resolves
// each <Peer Address> once, when the process creates its first participant, and drops a name
// that does not resolve then ("unknown address") for good: a tracker whose central host's name
// is not yet in DNS or /etc/hosts would run isolated for ever, its watchdog fed. So a service
// first waits, retrying, until every peer name resolves.

#include <chrono>
#include <string>
#include <vector>

#include "service/log.hpp"
#include "service/process.hpp"

namespace ldst::service {

/// The environment variables that deploy/cyclonedds/tracker.xml and central.xml use as peer
/// addresses: LDST_ADDRESS, LDST_CENTRAL.
const std::vector<std::string>& DdsPeerVariables();

/// The host part of a Cyclone peer address: "central", "central:7410" -> "central",
/// "10.0.0.1" -> itself, "[fe80::1]:7410" -> "fe80::1"; a bare IPv6 address is kept whole.
std::string PeerHost(const std::string& address);

/// Empty when `host` resolves (getaddrinfo: /etc/hosts, DNS), else the resolver's error text.
std::string ResolveError(const std::string& host);

/// Retry timing: the first retry after `first`, each next one after twice the previous, at most
/// `max` apart.
struct PeerRetry {
  std::chrono::milliseconds first{1000};
  std::chrono::milliseconds max{5000};
};

/// Waits until the host of every DdsPeerVariables() variable that is set and not empty
/// resolves. Each failed attempt logs one warning "dds_peer_unresolved" naming the variable, the
/// name, the error, the attempt and the next retry's delay (so at most one line per variable and
/// retry), and reports it to systemd (STATUS=); a name that resolves after a failure logs
/// "dds_peer_resolved". Returns true when all resolve, false when SIGINT/SIGTERM (held by
/// `stop_signals`) arrived meanwhile: the caller then stops cleanly, before touching DDS.
bool WaitForDdsPeerNames(Logger* logger, StopSignalsHeld* stop_signals, PeerRetry retry = {});

}  // namespace ldst::service
