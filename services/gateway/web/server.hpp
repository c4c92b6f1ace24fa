#pragma once
// The gateway's web view: an HTTP server (cpp-httplib, Debian's libcpp-httplib-dev) on its own
// listen address, HTTPS (httplib::SSLServer, tls_context.hpp) from the gateway's `tls` files when
// tls.cert_file is set, serving
//   /                  the page (WebOptions::root: index.html, app.js, style.css)
//   /leaflet/          Leaflet from Debian's libjs-leaflet (WebOptions::leaflet_dir)
//   /api/v1/...        the JSON API of json_api.hpp (the gRPC methods, in-process)
//   /api/v1/events     the live feed (feed.hpp), Server-Sent Events
//   /api/v1/events/tickets  POST: a single-use feed ticket (feed_tickets.hpp) for the caller
//   /api/v1/whoami     {"name", "role", "may_run", "may_activate"} of the caller
//   /api/v1/config     {"tile_url", "tokens_required"}
//   /api/v1/poses      the trackers' observer poses (sources.hpp PosesJson)
//   /metrics           Prometheus' text exposition 0.0.4 (metrics.hpp says what is in it)
//   /api/v1/trackers/{t}/calibrationRuns/{r}/residuals
//                      the run's per-sighting residuals after its fit (the "residuals" of its
//                      result, report/calibration_json.hpp), [] before it succeeded
// Identities and roles are the gRPC API's: the gateway's one AccessPolicy (CallGate::policy(), from
// the config's "access" section: tokens file, per-method rules): each /api route is checked as its
// ldst.v1 method (the feed as StreamTargetPositions, poses as ListTrackers, residuals as
// GetCalibrationRun; /metrics as the rule "Metrics", access_policy.hpp WebResourceRules) with
// "Authorization: Bearer TOKEN": no or an unknown token -> 401; a role too low -> 403 (each
// refusal counted: web_access_unauthenticated, web_access_denied). The live feed, which EventSource
// opens without headers, takes ?ticket=TICKET from POST /api/v1/events/tickets (made with the
// header) instead; an unknown, used or expired ticket
// -> 401. A token in a URL (?access_token=, on any path) -> 401 before routing: URLs end up in
// logs. The JSON API forwards the header to the in-process gRPC call, so the gRPC layer sees the
// same caller. Threads: httplib's pool of WebOptions::threads; each live feed holds one while it is
// open, so at most max_clients feeds are admitted (more get 503) and the rest serve requests.

#include <memory>
#include <thread>

#include <grpcpp/grpcpp.h>

#include "base/result.hpp"
#include "gateway/access_policy.hpp"
#include "gateway/web/feed.hpp"
#include "gateway/web/feed_tickets.hpp"
#include "gateway/web/options.hpp"
#include "gateway/web/parts.hpp"
#include "gateway/web/sources.hpp"

namespace httplib {
class Server;
}

namespace ldst::gateway {

class WebServer {
 public:
  /// Binds the listener and starts serving, with TLS when parts.tls has a
  /// certificate. `channel` reaches the gateway's own gRPC server (Server::InProcessChannel).
  /// kInvalidArgument (root, leaflet_dir, a tls file OpenSSL cannot load), kUnavailable (cannot
  /// listen).
  static Result<std::unique_ptr<WebServer>> Start(const WebOptions& options, const WebParts& parts,
                                                  std::shared_ptr<grpc::Channel> channel);
  ~WebServer();  // Stop()
  /// Ends the live feeds, stops the listener and joins its threads. Idempotent.
  void Stop();
  int port() const { return port_; }

 private:
  WebServer(const WebOptions& options, const WebParts& parts,
            std::shared_ptr<grpc::Channel> channel);
  void AddRoutes();
  void AddFeedRoute();
  void AddWebOnlyRoutes();
  /// The policy's decision for a caller with this Authorization value ("" = none); a refusal
  /// is counted (web_access_unauthenticated / web_access_denied).
  AccessDecision Authorize(std::string_view method, const std::string& authorization) const;

  WebOptions options_;
  const WebParts parts_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::TrackerApi::Stub> stub_;
  const AccessPolicy& policy_;  // the gateway's (parts_.gate), shared with the gRPC handlers
  EventFeed feed_;
  FeedTickets tickets_;
  std::unique_ptr<httplib::Server> http_;
  std::thread listener_;
  int port_ = 0;
  bool stopped_ = false;
};

}  // namespace ldst::gateway
