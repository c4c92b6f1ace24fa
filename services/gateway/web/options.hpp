#pragma once
// The gateway's web view (HTTP, or HTTPS from the gateway's `tls` files): where it listens and
// what it serves. Who may do what is the gateway's access policy (GatewayOptions::access,
// gateway/access_policy.hpp), as on gRPC; plaintext off loopback is refused as on gRPC
// (ValidateOptions, gateway.hpp).

#include <cstdint>
#include <string>

#include "base/result.hpp"
#include "service/installed_data.hpp"

namespace ldst::gateway {

struct WebOptions {
  /// host:port of the HTTP(S) listener; "" = off (the default). Port 0 = any free port.
  /// The documented address for a site is 127.0.0.1:8080. HTTPS when tls.cert_file is set.
  std::string listen;
  /// The page's files (index.html, app.js, style.css); served at /. Default: the installed page
  /// (<prefix>/share/ldst/web), or the source tree's for a gateway run from its build tree.
  std::string root = service::DataPath(service::kWebPage);
  /// Debian's libjs-leaflet; served at /leaflet/.
  std::string leaflet_dir = "/usr/share/javascript/leaflet";
  /// A tile URL template for Leaflet ("https://tiles.example/{z}/{x}/{y}.png"); "" = none (a
  /// plain background with a metric grid).
  std::string tile_url;
  std::int64_t max_clients = 8;            ///< live feeds (/api/v1/events) at once; more -> 503
  std::int64_t client_queue_depth = 4096;  ///< positions queued per live feed; beyond: oldest
                                           ///< dropped and counted
  std::int64_t threads = 16;               ///< HTTP worker threads (each feed holds one)
  /// Live-feed tickets (feed_tickets.hpp): each is valid this long after it was issued ...
  std::int64_t feed_ticket_ttl_ms = 30000;
  std::int64_t max_feed_tickets = 64;  ///< ... and at most this many are outstanding (more: 503)
};

/// InvalidArgument naming the member ("http.max_clients: ...").
Status ValidateWebOptions(const WebOptions& options);

}  // namespace ldst::gateway
