#include "gateway/options.hpp"

#include <map>

#include "base/exit_codes.hpp"
#include "cli/command_line.hpp"
#include "service/config.hpp"
#include "service/installed_data.hpp"
#include "service/process.hpp"
#include "service/screen_config.hpp"

namespace ldst::gateway {
namespace {

constexpr const char* kConfigHelp =
    R"(config file (--config FILE, JSON; every member optional, unknown members are errors;
flags given on the command line win):
  {
    "listen": "127.0.0.1:50051",        gRPC address (host:port, port 0 = any free port)
    "domain": 0,                        DDS domain id [0, 230]
    "db": "./ldst-gateway.db",          SQLite store (WAL)
    "log_level": "info",                debug | info | warn | error
    "process_id": "",                   ProcessStatus id; "" = gateway@host/pid
    "store": {
      "flush_interval_ms": 50,          a position batch is committed at least this often
      "flush_rows": 1000,               ... or as soon as it holds this many positions
      "queue_max_rows": 200000          positions waiting beyond this are dropped (counted)
    },
    "retention": {
      "max_age_s": 0,                   delete positions older than this (position time); 0 = keep
      "max_rows": 0,                    keep at most this many positions; 0 = no limit
      "prune_interval_ms": 1000         how often the limits are enforced (background)
    },
    "streams": { "queue_depth": 1024 }, positions queued per StreamTargetPositions client
                                        (a slow client loses the oldest, counted)
    "calibration": {
      "activate_timeout_ms": 10000,     ActivateCalibration waits this long for the republish
      "window_run_timeout_ms": 60000,   window run without a final reply -> FAILED
      "run_reply_grace_ms": 30000,      collect run: its timeout + this without a reply -> FAILED
      "run_persist_interval_ms": 500    progress of a run is written at most this often
    },
    "shutdown_grace_ms": 2000,          SIGTERM: open calls get this long before being cancelled
    "max_receive_message_bytes": 4194304, larger requests fail with RESOURCE_EXHAUSTED
    "observations": {                   checks of received Observations (tracker last seen):
      "trackers": [],                   allow-list of tracker ids ([] = any id)
      "max_future_s": 86400,            stamps further ahead of this clock are rejected
      "max_trackers": 4096              distinct ids kept when trackers is []
    },
    "tls": {                            gRPC and the web view; no cert_file = plaintext (loopback
                                        only, or --insecure)
      "cert_file": "server.crt",        server certificate chain (PEM)
      "key_file": "server.key",         its private key (PEM)
      "client_ca_file": "ca.crt",       verifies client certificates (mutual TLS); "" = none
      "require_client_certificate": false   true: a client without a certificate is refused
    },
    "access": {                         who may call what (docs/security.md, gRPC)
      "tokens_file": "/etc/ldst/tokens",  lines "<token> <identity> <role>" (chmod 600)
      "certificates": {"ops.example": "operator"},  client certificate name (SAN/CN) -> role
      "anonymous_role": "none",         role without credentials; default admin when no tokens
                                        file and no client CA are set, else none
      "methods": {"ListTrackers": "viewer"}   per-method minimum role (defaults: viewer reads,
                                        operator reference points and runs, admin activation,
                                        deletion and ListAuditRecords)
    },
    "http": {                           the web view (off unless listen is set): HTTPS with the
                                        "tls" files above, else plain HTTP; identities and roles:
                                        "access" above
      "listen": "",                     host:port, e.g. "127.0.0.1:8080"; port 0 = any free port
      "root": "<prefix>/share/ldst/web", the page's files (this binary's default: below)
      "leaflet_dir": "/usr/share/javascript/leaflet",   Debian's libjs-leaflet
      "tile_url": "",                   optional map tiles ({z}/{x}/{y}); "" = grid only
      "max_clients": 8,                 live feeds at once (more get 503)
      "client_queue_depth": 4096,       positions queued per live feed (a slow page loses
                                        the oldest, counted)
      "threads": 16,                    HTTP worker threads (>= max_clients + 2)
      "feed_ticket_ttl_ms": 30000,      a live-feed ticket (POST /api/v1/events/tickets with
                                        the token in the Authorization header; the feed is
                                        opened with ?ticket=) works once, within this time
      "max_feed_tickets": 64            unused tickets outstanding at most (more: 503)
    }
  }

A non-loopback listen or http.listen address without tls.cert_file is refused (exit 2, naming
the member) unless --insecure. Tokens are never taken from a URL: ?access_token= gets 401.

On start-up it prints "listening on HOST:PORT" on stdout, and "web page: http(s)://HOST:PORT/"
when the web view is on. Exit codes: 0 after SIGINT/SIGTERM, 2 bad flags/config, 1 runtime
failure.
)";

// The defaults that depend on where this binary is (service/installed_data.hpp).
std::string InstalledDefaultsHelp() {
  return "\nThis binary's defaults (installed: <prefix>/share/ldst; run from a build tree: the "
         "source tree):\n  http.root:      " +
         service::DataPath(service::kWebPage) +
         "\n  CYCLONEDDS_URI: " + service::DefaultCycloneDdsUri() +
         " (when the variable is unset or empty)\n";
}

Result<Role> RoleOf(const io::JsonValue& value, const std::string& where) {
  std::optional<Role> role = value.is_string() ? RoleFromName(value.AsString()) : std::nullopt;
  if (!role) return InvalidArgument(where + ": expected none, viewer, operator or admin");
  return *role;
}

// "name": "role" members of an object into `out`.
Status ReadRoleMap(const io::JsonValue& object, const std::string& where,
                   std::map<std::string, Role>* out) {
  if (!object.is_object()) return InvalidArgument(where + ": expected an object");
  for (const auto& [name, value] : object.AsObject()) {
    Result<Role> role = RoleOf(value, where + "." + name);
    if (!role.ok()) return role.status();
    (*out)[name] = *role;
  }
  return Status::Ok();
}

Status ReadTlsAndAccess(service::ConfigReader& root, GatewayOptions* o) {
  if (const io::JsonValue* tls = root.Child("tls")) {
    service::ConfigReader r(*tls, "gateway.tls");
    r.String("cert_file", &o->tls.cert_file).String("key_file", &o->tls.key_file);
    r.String("client_ca_file", &o->tls.client_ca_file);
    r.Bool("require_client_certificate", &o->tls.require_client_certificate);
    if (Status s = r.Finish(); !s.ok()) return s;
  }
  if (const io::JsonValue* access = root.Child("access")) {
    service::ConfigReader r(*access, "gateway.access");
    std::string anonymous;
    r.String("tokens_file", &o->access.tokens_file).String("anonymous_role", &anonymous);
    const io::JsonValue* certificates = r.Child("certificates");
    const io::JsonValue* methods = r.Child("methods");
    if (Status s = r.Finish(); !s.ok()) return s;
    if (!anonymous.empty()) {
      Result<Role> role = RoleOf(io::JsonValue(anonymous), "gateway.access.anonymous_role");
      if (!role.ok()) return role.status();
      o->access.anonymous_role = *role;
    }
    if (certificates != nullptr) {
      if (Status s = ReadRoleMap(*certificates, "gateway.access.certificates",
                                 &o->access.certificate_roles);
          !s.ok())
        return s;
    }
    if (methods != nullptr) {
      if (Status s = ReadRoleMap(*methods, "gateway.access.methods", &o->access.method_roles);
          !s.ok())
        return s;
    }
  }
  return Status::Ok();
}

Status ReadConfig(const io::JsonValue& json, CommandLine* cl) {
  GatewayOptions& o = cl->options;
  service::ConfigReader root(json, "gateway");
  std::string log_level;
  root.String("listen", &o.listen).Integer("domain", &o.domain).String("db", &o.store.path);
  root.String("log_level", &log_level).String("process_id", &o.process_id);
  root.Integer("shutdown_grace_ms", &o.shutdown_grace_ms);
  root.Integer("max_receive_message_bytes", &o.max_receive_message_bytes);
  if (Status s = service::ReadScreenConfig(root, "gateway", &o.observations); !s.ok()) return s;
  if (const io::JsonValue* store = root.Child("store")) {
    service::ConfigReader r(*store, "gateway.store");
    r.Integer("flush_interval_ms", &o.store.flush_interval_ms)
        .Integer("flush_rows", &o.store.flush_rows);
    r.Integer("queue_max_rows", &o.store.queue_max_rows);
    if (Status s = r.Finish(); !s.ok()) return s;
  }
  if (const io::JsonValue* retention = root.Child("retention")) {
    service::ConfigReader r(*retention, "gateway.retention");
    r.Integer("max_age_s", &o.store.retention.max_age_s)
        .Integer("max_rows", &o.store.retention.max_rows);
    r.Integer("prune_interval_ms", &o.store.retention.prune_interval_ms);
    if (Status s = r.Finish(); !s.ok()) return s;
  }
  if (const io::JsonValue* streams = root.Child("streams")) {
    service::ConfigReader r(*streams, "gateway.streams");
    r.Integer("queue_depth", &o.stream_queue_depth);
    if (Status s = r.Finish(); !s.ok()) return s;
  }
  if (const io::JsonValue* calibration = root.Child("calibration")) {
    service::ConfigReader r(*calibration, "gateway.calibration");
    r.Integer("activate_timeout_ms", &o.activate_timeout_ms);
    r.Integer("window_run_timeout_ms", &o.window_run_timeout_ms);
    r.Integer("run_reply_grace_ms", &o.run_reply_grace_ms);
    r.Integer("run_persist_interval_ms", &o.run_persist_interval_ms);
    if (Status s = r.Finish(); !s.ok()) return s;
  }
  if (const io::JsonValue* http = root.Child("http")) {
    service::ConfigReader r(*http, "gateway.http");
    WebOptions& w = o.http;
    r.String("listen", &w.listen).String("root", &w.root).String("leaflet_dir", &w.leaflet_dir);
    r.String("tile_url", &w.tile_url);
    r.Integer("max_clients", &w.max_clients).Integer("client_queue_depth", &w.client_queue_depth);
    r.Integer("threads", &w.threads).Integer("feed_ticket_ttl_ms", &w.feed_ticket_ttl_ms);
    r.Integer("max_feed_tickets", &w.max_feed_tickets);
    if (Status s = r.Finish(); !s.ok()) return s;
  }
  if (Status s = ReadTlsAndAccess(root, &o); !s.ok()) return s;
  if (Status s = root.Finish(); !s.ok()) return s;
  if (!log_level.empty() && !service::ParseLogLevel(log_level, &cl->log_level))
    return InvalidArgument("gateway.log_level: expected debug, info, warn or error, got \"" +
                           log_level + "\"");
  return Status::Ok();
}

// The flags, bound to `values` (which holds only the flags' values; the file comes first).
void AddFlags(CLI::App& app, GatewayOptions* values, std::string* config_path,
              std::string* log_level) {
  app.add_option("--config", *config_path, "JSON config file (format below)");
  app.add_option("--listen", values->listen,
                 "gRPC listen address host:port (port 0 = any free port)");
  app.add_option("--domain", values->domain, "DDS domain id");
  app.add_option("--db", values->store.path, "SQLite store path")->default_str("./ldst-gateway.db");
  app.add_option("--log-level", *log_level, "debug | info | warn | error");
  app.add_option("--retention-max-age-s", values->store.retention.max_age_s,
                 "delete target positions older than this many seconds (0 = keep)");
  app.add_option("--retention-max-rows", values->store.retention.max_rows,
                 "keep at most this many target positions (0 = no limit)");
  app.add_option("--retention-prune-interval-ms", values->store.retention.prune_interval_ms,
                 "how often retention is enforced");
  app.add_option("--stream-queue-depth", values->stream_queue_depth,
                 "positions queued per StreamTargetPositions client");
  app.add_option("--activate-timeout-ms", values->activate_timeout_ms,
                 "ActivateCalibration wait for the republished set");
  app.add_option("--process-id", values->process_id, "ProcessStatus id (default gateway@host/pid)");
  app.add_option("--http-listen", values->http.listen,
                 "web view listen address host:port (e.g. 127.0.0.1:8080; default off); HTTPS "
                 "when tls.cert_file is set, plaintext only on loopback unless --insecure");
  app.add_option("--http-root", values->http.root, "the web page's files");
  app.add_flag("--insecure", values->insecure,
               "allow plaintext gRPC and HTTP on a non-loopback listen address (no TLS: anyone "
               "on the network can read the traffic and replay tokens)");
}

// Copies the flags given on the command line over the file's values.
void ApplyFlags(const CLI::App& app, const GatewayOptions& values, GatewayOptions* o) {
  auto given = [&app](const char* name) { return app.count(name) > 0; };
  if (given("--listen")) o->listen = values.listen;
  if (given("--domain")) o->domain = values.domain;
  if (given("--db")) o->store.path = values.store.path;
  if (given("--process-id")) o->process_id = values.process_id;
  if (given("--retention-max-age-s"))
    o->store.retention.max_age_s = values.store.retention.max_age_s;
  if (given("--retention-max-rows")) o->store.retention.max_rows = values.store.retention.max_rows;
  if (given("--retention-prune-interval-ms"))
    o->store.retention.prune_interval_ms = values.store.retention.prune_interval_ms;
  if (given("--stream-queue-depth")) o->stream_queue_depth = values.stream_queue_depth;
  if (given("--activate-timeout-ms")) o->activate_timeout_ms = values.activate_timeout_ms;
  if (given("--http-listen")) o->http.listen = values.http.listen;
  if (given("--http-root")) o->http.root = values.http.root;
  if (given("--insecure")) o->insecure = values.insecure;
}

}  // namespace

Result<CommandLine> ParseCommandLine(const std::vector<std::string>& args, std::ostream& out,
                                     std::ostream& err) {
  CLI::App app(
      "The lds-tracker gRPC API (ldst.v1.TrackerApi) with its SQLite store, on the DDS bus.",
      "ldst-gateway");
  cli::Configure(app);
  GatewayOptions values;
  std::string config_path, log_level = "info";
  AddFlags(app, &values, &config_path, &log_level);
  app.footer(kConfigHelp + InstalledDefaultsHelp());
  CommandLine cl;
  if (std::optional<int> exit_code = cli::Parse(app, args, out, err)) {
    cl.exit_code = *exit_code;
    return cl;
  }
  Result<io::JsonValue> config = service::LoadConfigFile(config_path);
  if (!config.ok()) return InvalidArgument("--config: " + config.status().message());
  if (Status s = ReadConfig(*config, &cl); !s.ok()) return s;
  ApplyFlags(app, values, &cl.options);
  if (app.count("--log-level") > 0 && !service::ParseLogLevel(log_level, &cl.log_level))
    return InvalidArgument("--log-level: expected debug, info, warn or error, got \"" + log_level +
                           "\"");
  if (Status s = ValidateOptions(cl.options); !s.ok())
    return InvalidArgument("gateway." + s.message());
  return cl;
}

}  // namespace ldst::gateway
