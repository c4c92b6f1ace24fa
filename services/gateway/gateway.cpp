#include "gateway/gateway.hpp"

#include <algorithm>
#include <optional>

#include "base/config_limits.hpp"
#include "gateway/activations.hpp"
#include "gateway/api_server.hpp"
#include "gateway/bus_bridge.hpp"
#include "gateway/bus_endpoints.hpp"
#include "gateway/call.hpp"
#include "gateway/grpc_access.hpp"
#include "gateway/position_intake.hpp"
#include "gateway/reference_catalog.hpp"
#include "gateway/request_writer.hpp"
#include "gateway/run_coordinator.hpp"
#include "gateway/streams.hpp"
#include "gateway/tracker_directory.hpp"
#include "gateway/web/server.hpp"
#include "service/config.hpp"
#include "service/screen_config.hpp"

namespace ldst::gateway {
namespace {

/// The one rule for both listeners (gRPC `listen`, the web view's `http.listen`): plaintext only
/// on loopback, unless --insecure.
Status CheckPlaintextListen(const GatewayOptions& o, const std::string& member,
                            const std::string& listen, const char* protocol) {
  if (o.tls.enabled() || o.insecure || IsLoopbackListen(listen)) return Status::Ok();
  return FailedPrecondition(member + ": " + listen +
                            " is not a loopback address and tls.cert_file is not set: refusing "
                            "to serve plaintext " +
                            protocol +
                            " on the network (configure tls, or give --insecure to accept that "
                            "risk)");
}

}  // namespace

Status ValidateOptions(const GatewayOptions& o) {
  if (o.listen.empty() || o.listen.find(':') == std::string::npos)
    return InvalidArgument("listen: expected host:port, got \"" + o.listen + "\"");
  if (o.domain < 0 || o.domain > service::kMaxDomainId)
    return InvalidArgument("domain: must be in [0, " + std::to_string(service::kMaxDomainId) +
                           "], got " + std::to_string(o.domain));
  if (o.store.path.empty()) return InvalidArgument("db: must not be empty");
  if (o.stream_queue_depth < 1 || o.stream_queue_depth > 1000000)
    return InvalidArgument("streams.queue_depth: must be in [1, 1000000]");
  // Durations at most a day (base/config_limits.hpp): `now + milliseconds(x)` fits int64 ns.
  const auto duration_ms = [](std::int64_t ms, std::int64_t min) {
    return ms >= min && ms <= kMaxConfigDurationMs;
  };
  if (!duration_ms(o.activate_timeout_ms, 1))
    return InvalidArgument("calibration.activate_timeout_ms: must be in [1, 86400000]");
  if (!duration_ms(o.window_run_timeout_ms, 1))
    return InvalidArgument("calibration.window_run_timeout_ms: must be in [1, 86400000]");
  if (!duration_ms(o.run_reply_grace_ms, 0))
    return InvalidArgument("calibration.run_reply_grace_ms: must be in [0, 86400000]");
  if (!duration_ms(o.run_persist_interval_ms, 0))
    return InvalidArgument("calibration.run_persist_interval_ms: must be in [0, 86400000]");
  if (!duration_ms(o.shutdown_grace_ms, 0))
    return InvalidArgument("shutdown_grace_ms: must be in [0, 86400000]");
  if (Status s = ValidateTls(o.tls); !s.ok()) return s;
  if (Status s = CheckPlaintextListen(o, "listen", o.listen, "gRPC"); !s.ok()) return s;
  if (o.max_receive_message_bytes < 1024 || o.max_receive_message_bytes > 64 * 1024 * 1024)
    return InvalidArgument("max_receive_message_bytes: must be in [1024, 67108864]");
  if (Status s = service::ValidateScreenConfig(o.observations, "gateway"); !s.ok()) return s;
  if (Status s = ValidateStoreOptions(o.store); !s.ok()) return s;
  if (Status s = ValidateWebOptions(o.http); !s.ok()) return s;
  if (o.http.listen.empty()) return Status::Ok();
  return CheckPlaintextListen(o, "http.listen", o.http.listen, "HTTP");
}

// ---- Gateway ---------------------------------------------------------------------------------

/// The parts, in construction order (destroyed in reverse: the servers first, the store last).
struct Gateway::Parts {
  Parts(const GatewayOptions& o, service::Logger* l) : options(o), logger(l) {}

  GatewayOptions options;
  service::Logger* logger;
  service::Counters counters;
  std::unique_ptr<Store> store;
  std::optional<CallGate> gate;
  GatewayBus bus;
  std::optional<RequestWriter> requests;
  std::optional<TrackerDirectory> trackers;
  PositionHub hub;
  std::optional<PositionIntake> intake;
  std::optional<RunCoordinator> runs;
  std::optional<Activations> activations;
  std::optional<ReferenceCatalog> catalog;
  std::optional<BusBridge> bridge;
  std::unique_ptr<ApiServer> api;
  std::unique_ptr<WebServer> web;  // after api: it calls it through an in-process channel
};

Gateway::Gateway(const GatewayOptions& options, service::Logger* logger)
    : parts_(std::make_unique<Parts>(options, logger)) {}

Gateway::~Gateway() { Shutdown(); }

Result<std::unique_ptr<Gateway>> Gateway::Create(const GatewayOptions& options,
                                                 service::Logger* logger) {
  std::unique_ptr<Gateway> gateway(new Gateway(options, logger));
  if (Status s = gateway->Start(); !s.ok()) return s;
  return gateway;
}

Status Gateway::Start() {
  Parts& p = *parts_;
  const GatewayOptions& o = p.options;
  if (Status s = ValidateOptions(o); !s.ok()) return s;
  Result<AccessPolicy> access = AccessPolicy::Create(o.access, !o.tls.client_ca_file.empty());
  // Any access error (tokens file unreadable, loose permissions, bad lines) is configuration:
  // kInvalidArgument, so the process exits 2.
  if (!access.ok()) return InvalidArgument(access.status().message());
  Result<std::unique_ptr<Store>> store = Store::Open(o.store, &p.counters, p.logger);
  if (!store.ok())
    return Status(store.status().code(), o.store.path + ": " + store.status().message());
  p.store = std::move(store).value();
  Store* db = p.store.get();
  p.gate.emplace(std::move(access).value(), AuditLog(db, &p.counters, p.logger), &p.counters,
                 p.logger);
  p.trackers.emplace(db, p.logger);
  p.intake.emplace(db, &p.hub, &*p.trackers, &p.counters, p.logger);
  if (Status s = p.intake->Load(); !s.ok())
    return Status(s.code(), o.store.path + ": pending gaps: " + s.message());
  if (Status s = CreateGatewayBus(o.domain, &p.bus); !s.ok()) return s;
  p.requests.emplace(&*p.bus.requests.writer, o.domain);
  p.runs.emplace(&o, db, &*p.requests, &p.counters, p.logger);
  p.activations.emplace(o.activate_timeout_ms, &*p.requests, db, &*p.trackers, &p.counters,
                        p.logger);
  p.catalog.emplace(db, &*p.bus.references.writer, &p.counters, p.logger);
  p.bridge.emplace(&p.bus, o.observations,
                   BridgeSinks{&*p.intake, &*p.trackers, &*p.runs, &*p.activations, db},
                   &p.counters, p.logger);
  if (Status s = p.bridge->Start(o.process_id); !s.ok()) return s;
  Result<std::vector<TrackerRow>> trackers = db->LoadTrackers();
  if (!trackers.ok()) return trackers.status();
  p.trackers->Load(*trackers);
  if (Status s = p.catalog->Republish(); !s.ok()) return s;
  if (Status s = p.runs->Resume(); !s.ok()) return s;
  const ApiParts api{
      &*p.gate,    db,     &*p.trackers, &*p.runs, &*p.activations,
      &*p.catalog, &p.hub, &p.counters,  p.logger, static_cast<std::size_t>(o.stream_queue_depth)};
  Result<std::unique_ptr<ApiServer>> server = ApiServer::Start(o, api);
  if (!server.ok()) return server.status();
  p.api = std::move(server).value();
  if (o.http.listen.empty()) return Status::Ok();
  const WebParts web{&*p.gate, &*p.trackers,         db, &p.counters, p.logger,
                     &o.tls,   o.activate_timeout_ms};
  Result<std::unique_ptr<WebServer>> started =
      WebServer::Start(o.http, web, p.api->InProcessChannel());
  if (!started.ok()) return started.status();
  p.web = std::move(started).value();
  return Status::Ok();
}

int Gateway::port() const { return parts_->api ? parts_->api->port() : 0; }
int Gateway::http_port() const { return parts_->web ? parts_->web->port() : 0; }
const bus::Participant& Gateway::participant() const { return *parts_->bus.participant; }
Store& Gateway::store() { return *parts_->store; }
service::Counters& Gateway::counters() { return parts_->counters; }

Status Gateway::Run(const bus::GuardCondition* stop) {
  return parts_->bridge->Run(stop, "serving on port " + std::to_string(port()));
}

void Gateway::RequestStop() {
  if (parts_->bridge) parts_->bridge->RequestStop();
}

void Gateway::Shutdown() {
  if (shut_down_) return;
  shut_down_ = true;
  Parts& p = *parts_;
  if (p.web) p.web->Stop();  // first: its feed holds a stream on the server
  const grpc::Status closing(grpc::StatusCode::UNAVAILABLE, "the gateway is shutting down");
  if (p.api) p.api->StopServing();
  p.hub.CloseAll(closing);
  if (p.runs) p.runs->registry().CloseAll(closing);
  if (p.activations) p.activations->CloseAll(closing);
  if (p.api)
    p.api->Shutdown(std::chrono::system_clock::now() +
                    std::chrono::milliseconds(p.options.shutdown_grace_ms));
  if (p.activations) p.activations->CloseAll(closing);
  if (p.store != nullptr) p.store->Close();
  p.logger->Info("stopped", {});
}

}  // namespace ldst::gateway
