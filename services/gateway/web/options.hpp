#pragma once
// The gateway's web view (HTTP): where it listens, what it serves, who may do what.

#include <cstdint>
#include <string>

#include "base/result.hpp"

namespace ldst::gateway {

/// Where the package installs the page: <prefix>/share/ldst/web (cmake/LdstInstall.cmake).
const char* DefaultWebRoot();

struct WebOptions {
  /// host:port of the HTTP listener; "" = off (the default). Port 0 = any free port.
  /// The documented address for a site is 127.0.0.1:8080.
  std::string listen;
  /// The page's files (index.html, app.js, style.css); served at /.
  std::string root = DefaultWebRoot();
  /// Debian's libjs-leaflet; served at /leaflet/.
  std::string leaflet_dir = "/usr/share/javascript/leaflet";
  /// Bearer tokens in gateway/access_policy.hpp's format ("TOKEN IDENTITY ROLE" lines, chmod
  /// 600). "" = no tokens: every caller is anonymous with the policy's default role (admin
  /// when nothing is configured, as on the gRPC API).
  std::string tokens_file;
  /// A tile URL template for Leaflet ("https://tiles.example/{z}/{x}/{y}.png"); "" = none (a
  /// plain background with a metric grid).
  std::string tile_url;
  std::int64_t max_clients = 8;            ///< live feeds (/api/v1/events) at once; more -> 503
  std::int64_t client_queue_depth = 4096;  ///< positions queued per live feed; beyond: oldest
                                           ///< dropped and counted
  std::int64_t threads = 16;               ///< HTTP worker threads (each feed holds one)
};

/// InvalidArgument naming the member ("http.max_clients: ...").
Status ValidateWebOptions(const WebOptions& options);

}  // namespace ldst::gateway
