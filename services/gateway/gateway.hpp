#pragma once
// ldst-gateway: the external gRPC API of lds-tracker (proto/ldst/v1/ldst.proto) in front of the
// DDS bus, with an embedded SQLite store (gateway/store.hpp).
//
// What it does
//   * Reference points: owns the catalog. Create/Delete commit to the store, then publish on
//     ldst/ReferencePoint (kCatalog, transient-local); every stored point is republished at
//     start-up; a delete publishes deleted = true, then disposes the instance.
//   * Calibration runs: CreateCalibrationRun commits a PENDING run, then publishes a
//     CalibrationRequest (request_id = run id); CalibrationReply PROGRESS replies
//     moves it to COLLECTING / RUNNING, the final reply to SUCCEEDED or FAILED.
//   * Calibrations: records every CalibrationParameters version seen (the calibration service
//     owns "current": the last version it published is current). ActivateCalibration sends a
//     CalibrationRequest of kind ACTIVATE and answers once the service republished the set.
//   * Target positions: stores every TargetPosition (batched) and streams them live.
//   * Trackers: seen on Observation, TargetPosition, ProcessStatus and CalibrationParameters.
//   * Processes: the latest ProcessStatus of each process on the bus (TrackerDirectory), served
//     with the gateway's own numbers on the web view's /metrics (web/metrics.hpp).
//   * grpc.health.v1.Health (default service) and server reflection.
//
// Parts (each its own header): the store; the CallGate every call begins at (access, audit);
// the TrackerDirectory; the RunCoordinator (runs, the run registry, requests) and the
// Activations; the ReferenceCatalog; the PositionIntake (streams, gaps, store queue); the
// BusBridge (the DDS loop); the ApiServer (gRPC) and the WebServer. Handlers get the parts
// they use.
//
// Threads: the DDS loop runs in Run() on the caller's thread (main); gRPC handlers run on
// gRPC's callback threads; the store has its own writer thread. Nothing the DDS loop does
// waits for a gRPC client.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "base/result.hpp"
#include "bus/entity.hpp"
#include "bus/waitset.hpp"
#include "gateway/access_policy.hpp"
#include "gateway/store.hpp"
#include "gateway/web/options.hpp"
#include "messages/observation_screen.hpp"
#include "service/counters.hpp"
#include "service/log.hpp"

namespace ldst::gateway {

/// TLS of the gRPC port (grpc_access.hpp) and of the web view (web/tls_context.hpp) from PEM
/// files. No cert_file = plaintext.
struct TlsOptions {
  std::string cert_file;       ///< server certificate chain (PEM)
  std::string key_file;        ///< its private key (PEM)
  std::string client_ca_file;  ///< "" = no client certificates; else CA(s) that sign them (mTLS)
  /// With a client CA: true = every client must present a certificate it signed; false = a
  /// client may connect without one (and identify with a token), but a certificate it presents
  /// must verify.
  bool require_client_certificate = false;
  bool enabled() const { return !cert_file.empty(); }
};

struct GatewayOptions {
  std::string listen = "127.0.0.1:50051";  ///< host:port; port 0 = any free port
  std::int64_t domain = 0;                 ///< DDS domain id
  std::string process_id;                  ///< ProcessStatus id; "" = gateway@host/pid
  StoreOptions store;
  std::int64_t stream_queue_depth = 1024;      ///< positions queued per StreamTargetPositions call
  std::int64_t activate_timeout_ms = 10000;    ///< ActivateCalibration waits this long
  std::int64_t window_run_timeout_ms = 60000;  ///< window run without a final reply -> FAILED
  std::int64_t run_reply_grace_ms = 30000;     ///< collect run: timeout + this -> FAILED
  std::int64_t run_persist_interval_ms =
      500;                                ///< progress updates of a run written at most this often
  std::int64_t shutdown_grace_ms = 2000;  ///< grpc Server::Shutdown deadline
  TlsOptions tls;
  AccessOptions access;
  /// Allows gRPC and the web view on a non-loopback address without TLS (flag --insecure only).
  bool insecure = false;
  WebOptions http;  ///< the web view (gateway/web/server.hpp); off by default
  /// Largest request message accepted (bytes); a larger one fails with RESOURCE_EXHAUSTED before
  /// any handler runs. [1024, 64 MiB]; gRPC's own default is 4 MiB.
  std::int64_t max_receive_message_bytes = 4 * 1024 * 1024;
  /// Checks of received Observations before a tracker is recorded as seen
  /// (service/screen_config.hpp; the "observations" member).
  msg::ScreenOptions observations;
};

/// Checks the options (InvalidArgument naming the member, as in the config file). A listen
/// address (gRPC `listen` or the web view's `http.listen`) that is not loopback (127.0.0.0/8,
/// ::1, localhost) without tls.cert_file is kFailedPrecondition naming the member, unless
/// `insecure`.
Status ValidateOptions(const GatewayOptions& options);

class Gateway {
 public:
  /// Opens the store, joins the DDS domain, republishes the catalog, resumes tracking runs in
  /// progress and starts the gRPC server. Errors: kInvalidArgument (options), kIoError /
  /// kFailedPrecondition (store), kUnavailable (cannot listen / DDS).
  static Result<std::unique_ptr<Gateway>> Create(const GatewayOptions& options,
                                                 service::Logger* logger);
  ~Gateway();

  /// The TCP port the server listens on.
  int port() const;
  /// The TCP port of the web view; 0 when it is off.
  int http_port() const;
  const bus::Participant& participant() const;

  /// Runs the DDS loop until `stop` triggers (e.g. ShutdownSignal::guard()) or RequestStop().
  Status Run(const bus::GuardCondition* stop);
  /// Makes Run() return (thread-safe).
  void RequestStop();
  /// Finishes open streams, shuts the gRPC server down (deadline shutdown_grace_ms) and writes
  /// what the store has queued. Idempotent; the destructor calls it.
  void Shutdown();

  Store& store();
  service::Counters& counters();

 private:
  struct Parts;  // gateway.cpp
  Gateway(const GatewayOptions& options, service::Logger* logger);
  Status Start();

  std::unique_ptr<Parts> parts_;
  bool shut_down_ = false;
};

}  // namespace ldst::gateway
