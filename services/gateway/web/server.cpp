#include "gateway/web/server.hpp"

#include <charconv>
#include <filesystem>
#include <regex>

#include <fmt/format.h>

#include "gateway/api_util.hpp"
#include "gateway/web/json_api.hpp"
#include "gateway/web/metrics_source.hpp"
#include "gateway/web/prometheus_text.hpp"
#include "gateway/web/tls_context.hpp"
#include "io/json.hpp"

// clang-format off: <httplib.h> comes last, because it pulls in <resolv.h>, whose macro _res breaks
// Eigen's headers.
#include <httplib.h>
// clang-format on

namespace ldst::gateway {
namespace {

constexpr auto kUnaryDeadline = std::chrono::milliseconds(10000);
constexpr auto kFeedWait = std::chrono::milliseconds(500);
constexpr std::size_t kMaxBodyBytes = 64 * 1024;

void Send(httplib::Response& res, const JsonReply& reply) {
  res.status = reply.http_status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(reply.body, "application/json");
}

/// The caller's Authorization value ("" = none). Only the header: a token in a URL is refused
/// before routing (RefuseTokenInUrl).
std::string AuthorizationOf(const httplib::Request& req) {
  return req.get_header_value("Authorization");
}

/// A token in the URL (?access_token=, as the feed took it before tickets) is refused on every
/// path: URLs end up in access logs, proxies and browser history.
httplib::Server::HandlerResponse RefuseTokenInUrl(const httplib::Request& req,
                                                  httplib::Response& res) {
  if (!req.has_param("access_token")) return httplib::Server::HandlerResponse::Unhandled;
  Send(res, ErrorReply(grpc::StatusCode::UNAUTHENTICATED,
                       "access_token: a token in a URL is refused (URLs end up in logs); send "
                       "\"Authorization: Bearer TOKEN\", and open the live feed with a ticket "
                       "from POST /api/v1/events/tickets"));
  return httplib::Server::HandlerResponse::Handled;
}

/// The server: HTTPS from `tls` when it has a certificate, else plain HTTP. The TLS set-up's
/// error goes to `*error`.
std::unique_ptr<httplib::Server> MakeHttpServer(const TlsOptions& tls, Status* error) {
  if (!tls.enabled()) return std::make_unique<httplib::Server>();
  auto https = std::make_unique<httplib::SSLServer>([&tls, error](SSL_CTX& ctx) {
    *error = ConfigureServerTls(ctx, tls);
    return error->ok();
  });
  if (error->ok() && !https->is_valid())
    *error = InvalidArgument("tls: cannot create the web view's TLS context");
  return https;
}

/// The access decision for `method`, and the reply when it is refused.
std::optional<JsonReply> Refusal(const AccessDecision& decision) {
  if (decision.status.ok()) return std::nullopt;
  return ErrorReply(ToGrpc(decision.status).error_code(), decision.status.message());
}

ApiRequest ApiRequestOf(const httplib::Request& req, std::string authorization) {
  ApiRequest r;
  for (std::size_t i = 1; i < req.matches.size(); ++i) r.captures.push_back(req.matches[i]);
  for (const auto& [key, value] : req.params) r.query.emplace_back(key, value);
  r.body = req.body;
  r.authorization = std::move(authorization);
  return r;
}

Result<std::pair<std::string, int>> SplitListen(const std::string& listen) {
  const std::size_t colon = listen.rfind(':');
  int port = -1;
  if (colon != std::string::npos && colon > 0) {
    const char* begin = listen.data() + colon + 1;
    const char* end = listen.data() + listen.size();
    auto [ptr, ec] = std::from_chars(begin, end, port);
    if (ec != std::errc() || ptr != end) port = -1;
  }
  if (port < 0 || port > 65535)
    return InvalidArgument("http.listen: expected host:port with port in [0, 65535], got \"" +
                           listen + "\"");
  return std::make_pair(listen.substr(0, colon), port);
}

}  // namespace

Status ValidateWebOptions(const WebOptions& o) {
  if (!o.listen.empty()) {
    if (Result<std::pair<std::string, int>> split = SplitListen(o.listen); !split.ok())
      return split.status();
  }
  if (o.max_clients < 1 || o.max_clients > 1000)
    return InvalidArgument("http.max_clients: must be in [1, 1000]");
  if (o.client_queue_depth < 1 || o.client_queue_depth > 1000000)
    return InvalidArgument("http.client_queue_depth: must be in [1, 1000000]");
  if (o.threads < o.max_clients + 2 || o.threads > 1024)
    return InvalidArgument("http.threads: must be in [max_clients + 2, 1024]");
  if (o.feed_ticket_ttl_ms < 100 || o.feed_ticket_ttl_ms > 600000)
    return InvalidArgument("http.feed_ticket_ttl_ms: must be in [100, 600000]");
  if (o.max_feed_tickets < 1 || o.max_feed_tickets > 100000)
    return InvalidArgument("http.max_feed_tickets: must be in [1, 100000]");
  return Status::Ok();
}

WebServer::WebServer(const WebOptions& options, const WebParts& parts,
                     std::shared_ptr<grpc::Channel> channel)
    : options_(options),
      parts_(parts),
      channel_(std::move(channel)),
      stub_(v1::TrackerApi::NewStub(channel_)),
      policy_(parts.gate->policy()),
      feed_(static_cast<std::size_t>(options.max_clients),
            static_cast<std::size_t>(options.client_queue_depth), parts.counters),
      tickets_(static_cast<std::size_t>(options.max_feed_tickets),
               std::chrono::milliseconds(options.feed_ticket_ttl_ms)) {}

Result<std::unique_ptr<WebServer>> WebServer::Start(const WebOptions& options,
                                                    const WebParts& parts,
                                                    std::shared_ptr<grpc::Channel> channel) {
  if (Status s = ValidateWebOptions(options); !s.ok()) return s;
  Result<std::pair<std::string, int>> listen = SplitListen(options.listen);
  if (!listen.ok()) return listen.status();
  if (!std::filesystem::is_regular_file(std::filesystem::path(options.root) / "index.html"))
    return InvalidArgument("http.root: no index.html in " + options.root);
  if (!std::filesystem::is_regular_file(std::filesystem::path(options.leaflet_dir) / "leaflet.js"))
    return InvalidArgument("http.leaflet_dir: no leaflet.js in " + options.leaflet_dir +
                           " (install libjs-leaflet)");
  std::unique_ptr<WebServer> web(new WebServer(options, parts, std::move(channel)));
  const TlsOptions& tls = *parts.tls;
  Status tls_error = Status::Ok();
  web->http_ = MakeHttpServer(tls, &tls_error);
  if (!tls_error.ok()) return tls_error;
  httplib::Server& http = *web->http_;
  const std::size_t threads = static_cast<std::size_t>(options.threads);
  http.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  http.set_payload_max_length(kMaxBodyBytes);
  http.set_read_timeout(5, 0);
  http.set_write_timeout(5, 0);
  http.set_keep_alive_timeout(1);  // an idle keep-alive connection holds a thread this long
  web->AddRoutes();
  const auto& [host, port] = *listen;
  web->port_ =
      port == 0 ? http.bind_to_any_port(host) : (http.bind_to_port(host, port) ? port : -1);
  if (web->port_ <= 0)
    return Status{StatusCode::kUnavailable,
                  "http.listen: cannot listen on " + options.listen + " (address in use?)"};
  web->listener_ = std::thread([&http] { http.listen_after_bind(); });
  parts.logger->Info("http_listening", {{"listen", options.listen},
                                        {"port", web->port_},
                                        {"tls", tls.enabled()},
                                        {"client_ca", !tls.client_ca_file.empty()}});
  return web;
}

WebServer::~WebServer() { Stop(); }

void WebServer::Stop() {
  if (stopped_) return;
  stopped_ = true;
  feed_.Close();  // the feeds' handlers return (their sources stop), freeing their threads
  if (http_) http_->stop();
  if (listener_.joinable()) listener_.join();
}

AccessDecision WebServer::Authorize(std::string_view method,
                                    const std::string& authorization) const {
  AccessDecision decision = policy_.Authorize(
      method, authorization.empty() ? std::nullopt : std::optional<std::string_view>(authorization),
      {});
  if (!decision.status.ok())
    parts_.counters->Increment(decision.status.code() == StatusCode::kUnauthenticated
                                   ? "web_access_unauthenticated"
                                   : "web_access_denied");
  return decision;
}

void WebServer::AddRoutes() {
  httplib::Server& http = *http_;
  http.set_pre_routing_handler(RefuseTokenInUrl);
  (void)http.set_mount_point("/leaflet", options_.leaflet_dir);
  (void)http.set_mount_point("/", options_.root);
  for (const ApiRoute& route : ApiRoutes()) {
    auto handler = [this, &route](const httplib::Request& req, httplib::Response& res) {
      const std::string authorization = AuthorizationOf(req);
      const AccessDecision decision = Authorize(route.rpc, authorization);
      const ApiRequest request = ApiRequestOf(req, authorization);
      const auto deadline =
          std::string_view(route.rpc) == "ActivateCalibration"
              ? std::chrono::milliseconds(parts_.activate_timeout_ms) + kUnaryDeadline
              : kUnaryDeadline;
      std::optional<JsonReply> refused = Refusal(decision);
      const JsonReply reply =
          refused ? *std::move(refused) : route.call(stub_.get(), request, deadline);
      // A state-changing call answered here (refused, or a body or query that does not parse)
      // never reached its audited gRPC handler: its record is written here, by the same gate.
      if (!reply.from_rpc && route.resource != nullptr)
        parts_.gate->Audit(decision, route.rpc, route.resource(request), reply.status);
      Send(res, reply);
    };
    if (std::string_view(route.http_method) == "POST")
      http.Post(route.pattern, handler);
    else
      http.Get(route.pattern, handler);
  }
  AddFeedRoute();
  AddWebOnlyRoutes();
}

void WebServer::AddFeedRoute() {
  // A ticket for the caller of this POST (checked as StreamTargetPositions, as the feed is).
  http_->Post("/api/v1/events/tickets", [this](const httplib::Request& req,
                                               httplib::Response& res) {
    const std::string authorization = AuthorizationOf(req);
    if (std::optional<JsonReply> refused =
            Refusal(Authorize("StreamTargetPositions", authorization)))
      return Send(res, *refused);
    Result<std::string> ticket = tickets_.Issue(authorization, FeedTickets::Clock::now());
    if (!ticket.ok())
      return Send(res, ErrorReply(ToGrpc(ticket.status()).error_code(), ticket.status().message()));
    io::JsonValue out = io::JsonValue::Object{};
    out.Set("ticket", *ticket);
    out.Set("expires_in_ms", static_cast<double>(tickets_.lifetime().count()));
    Send(res, {200, io::WriteJson(out, 0)});
  });
  // The feed: with ?ticket= (a browser's EventSource) the ticket's caller, else the
  // Authorization header's (clients that can set headers).
  http_->Get("/api/v1/events", [this](const httplib::Request& req, httplib::Response& res) {
    std::string authorization = AuthorizationOf(req);
    if (req.has_param("ticket")) {
      Result<std::string> redeemed =
          tickets_.Redeem(req.get_param_value("ticket"), FeedTickets::Clock::now());
      if (!redeemed.ok())
        return Send(res,
                    ErrorReply(grpc::StatusCode::UNAUTHENTICATED, redeemed.status().message()));
      authorization = std::move(redeemed).value();
    }
    if (std::optional<JsonReply> refused =
            Refusal(Authorize("StreamTargetPositions", authorization)))
      return Send(res, *refused);
    std::shared_ptr<FeedClient> client = feed_.Add();
    if (!client)
      return Send(res, ErrorReply(grpc::StatusCode::UNAVAILABLE,
                                  fmt::format("the live feed serves {} clients at most",
                                              options_.max_clients)));
    auto sources = std::make_shared<FeedSources>(parts_, channel_, client, authorization);
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider(
        "text/event-stream",
        [client](std::size_t, httplib::DataSink& sink) {
          std::string frame;
          if (!client->Next(&frame, kFeedWait)) {
            sink.done();
            return true;
          }
          return sink.write(frame.data(), frame.size());
        },
        [this, client, sources](bool) {
          sources->Stop();
          feed_.Remove(client);
        });
  });
}

void WebServer::AddWebOnlyRoutes() {
  // A web-only route, checked as the gRPC method `rpc`.
  auto guarded = [this](const char* rpc, auto body) {
    return [this, rpc, body](const httplib::Request& req, httplib::Response& res) {
      const AccessDecision decision = Authorize(rpc, AuthorizationOf(req));
      if (std::optional<JsonReply> refused = Refusal(decision)) return Send(res, *refused);
      Send(res, body(req, decision.identity));
    };
  };
  http_->Get("/api/v1/whoami",
             guarded("ListTrackers", [this](const httplib::Request&, const Identity& who) {
               io::JsonValue out = io::JsonValue::Object{};
               out.Set("name", who.name);
               out.Set("role", RoleName(who.role));
               out.Set("may_run", policy_.Check("CreateCalibrationRun", who).ok());
               out.Set("may_activate", policy_.Check("ActivateCalibration", who).ok());
               return JsonReply{200, io::WriteJson(out, 0)};
             }));
  http_->Get("/api/v1/config", [this](const httplib::Request&, httplib::Response& res) {
    io::JsonValue out = io::JsonValue::Object{};  // no secrets: readable without a token
    out.Set("tile_url", options_.tile_url);
    out.Set("tokens_required", policy_.anonymous_role() == Role::kNone);
    Send(res, {200, io::WriteJson(out, 0)});
  });
  // Prometheus' scrape: the rule kMetricsRule (access_policy.hpp: viewer), so a scraper sends a
  // viewer's token ("Authorization: Bearer", Prometheus' authorization.credentials_file), or
  // none where the policy gives anonymous callers a role.
  http_->Get("/metrics", [this](const httplib::Request& req, httplib::Response& res) {
    if (std::optional<JsonReply> refused = Refusal(Authorize(kMetricsRule, AuthorizationOf(req))))
      return Send(res, *refused);
    Result<std::string> text = GatewayMetricsText(
        TakeMetricsSnapshot(parts_, feed_.size(), static_cast<std::size_t>(options_.max_clients)));
    if (!text.ok()) {
      parts_.logger->Error("metrics_failed", {{"reason", text.status().ToString()}});
      return Send(res, ErrorReply(grpc::StatusCode::INTERNAL, text.status().message()));
    }
    res.set_header("Cache-Control", "no-store");
    res.set_content(*text, kPrometheusContentType);
  });
  http_->Get("/api/v1/poses",
             guarded("ListTrackers", [this](const httplib::Request&, const Identity&) {
               return JsonReply{200, PosesJson(*parts_.trackers)};
             }));
  http_->Get(R"(/api/v1/trackers/([^/:]+)/calibrationRuns/([^/:]+)/residuals)",
             guarded("GetCalibrationRun", [this](const httplib::Request& req, const Identity&) {
               Result<std::optional<RunRow>> run = parts_.store->GetRun(req.matches[2]);
               if (!run.ok()) return ErrorReply(grpc::StatusCode::INTERNAL, run.status().message());
               if (!*run || (*run)->tracker_id != req.matches[1].str())
                 return ErrorReply(
                     grpc::StatusCode::NOT_FOUND,
                     "run " + RunName(req.matches[1].str(), req.matches[2].str()) + " not found");
               if ((*run)->result_json.empty()) return JsonReply{200, "[]"};
               Result<io::JsonValue> result = io::ParseJson((*run)->result_json);
               const io::JsonValue* residuals = result.ok() ? result->Find("residuals") : nullptr;
               return JsonReply{200, residuals ? io::WriteJson(*residuals, 0) : "[]"};
             }));
}

}  // namespace ldst::gateway
