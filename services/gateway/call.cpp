#include "gateway/call.hpp"

#include "gateway/grpc_access.hpp"

namespace ldst::gateway {

grpc::Status Invalid(std::string message) {
  return {grpc::StatusCode::INVALID_ARGUMENT, std::move(message)};
}

grpc::Status Missing(std::string message) {
  return {grpc::StatusCode::NOT_FOUND, std::move(message)};
}

std::optional<grpc::Status> TooLate(const grpc::CallbackServerContext& context) {
  if (!context.IsCancelled() && context.deadline() > std::chrono::system_clock::now())
    return std::nullopt;
  return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                      "the deadline passed before the request was handled: nothing was changed");
}

Result<std::int64_t> KeyInt(const std::vector<std::string>& keys, std::size_t i,
                            std::int64_t absent) {
  if (keys.empty()) return absent;
  return TokenInt(keys.at(i));
}

grpc::Status StoreWriteFailed(const Store& store, service::Counters* counters,
                              service::Logger* logger, std::string_view what,
                              const Status& status) {
  const grpc::Status answer = store.disk_full()
                                  ? grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED,
                                                 "store disk full: " + status.message())
                                  : ToGrpc(status);
  counters->Increment("store_write_failed");
  logger->Error("store_write_failed", {{"call", std::string(what)},
                                       {"grpc_code", static_cast<double>(answer.error_code())},
                                       {"disk_full", store.disk_full()},
                                       {"reason", status.ToString()}});
  return answer;
}

// ---- AuditLog --------------------------------------------------------------------------------

void AuditLog::Write(AuditRecordRow* record) const {
  if (Status s = store_->AppendAuditRecord(record); !s.ok()) {
    counters_->Increment("audit_records_failed");
    logger_->Error("audit_record_failed", {{"method", record->method},
                                           {"resource", record->resource},
                                           {"identity", record->identity},
                                           {"status_code", record->status_code},
                                           {"reason", s.ToString()}});
  }
}

namespace {

void WriteResult(const AuditLog& audit, AuditRecordRow* record, const grpc::Status& status) {
  record->status_code = static_cast<std::int32_t>(status.error_code());
  record->status_message = status.error_message();
  audit.Write(record);
}

}  // namespace

// ---- PendingCall -----------------------------------------------------------------------------

void PendingCall::Finish(const grpc::Status& status) {
  if (record_) WriteResult(*audit_, &*record_, status);
  record_.reset();
  reactor_->Finish(status);
}

// ---- UnaryCall -------------------------------------------------------------------------------

UnaryCall::UnaryCall(const CallGate* gate, grpc::CallbackServerContext* context,
                     AccessDecision decision, std::optional<AuditRecordRow> record)
    : gate_(gate),
      reactor_(context->DefaultReactor()),
      decision_(std::move(decision)),
      record_(std::move(record)) {}

void UnaryCall::set_resource(std::string resource) {
  if (record_) record_->resource = std::move(resource);
}

PendingCall UnaryCall::Defer() {
  deferred_ = true;
  return PendingCall(&gate_->audit_, reactor_, std::move(record_));
}

grpc::ServerUnaryReactor* UnaryCall::Finish(const grpc::Status& status) {
  if (record_) WriteResult(gate_->audit_, &*record_, status);
  reactor_->Finish(status);
  return reactor_;
}

// ---- CallGate --------------------------------------------------------------------------------

AccessDecision CallGate::Authorize(grpc::CallbackServerContext* context,
                                   std::string_view method) const {
  AccessDecision decision =
      policy_.Authorize(method, AuthorizationOf(*context), CertificateNamesOf(*context));
  if (!decision.status.ok()) {
    counters_->Increment(decision.status.code() == StatusCode::kUnauthenticated
                             ? "access_unauthenticated"
                             : "access_denied");
    logger_->Warn("access_denied",
                  {{"method", std::string(method)},
                   {"identity", decision.identity.name},
                   {"identity_source", IdentitySourceName(decision.identity.source)},
                   {"role", RoleName(decision.identity.role)},
                   {"peer", context->peer()},
                   {"reason", decision.status.ToString()}});
  }
  return decision;
}

std::optional<AuditRecordRow> CallGate::RecordOf(const AccessDecision& decision,
                                                 std::string_view method,
                                                 std::string resource) const {
  const std::optional<MethodRule> rule = policy_.Rule(method);
  if (!rule || !rule->changes_state) return std::nullopt;
  return AuditTemplate(decision, method, std::move(resource));
}

grpc::ServerUnaryReactor* CallGate::Unary(grpc::CallbackServerContext* context,
                                          std::string_view method, std::string resource,
                                          const Body& body) const {
  AccessDecision decision = Authorize(context, method);
  std::optional<AuditRecordRow> record = RecordOf(decision, method, std::move(resource));
  const bool changes_state = record.has_value();
  UnaryCall call(this, context, std::move(decision), std::move(record));
  if (!call.decision().status.ok()) return call.Finish(ToGrpc(call.decision().status));
  if (changes_state) {
    if (std::optional<grpc::Status> late = TooLate(*context)) return call.Finish(*late);
  }
  const Reply reply = body(call);
  if (call.deferred_) return call.reactor_;
  if (reply.deferred())  // a body bug: deferred without taking the call
    return call.Finish({grpc::StatusCode::INTERNAL, "handler deferred without taking the call"});
  return call.Finish(reply.status());
}

void CallGate::Audit(const AccessDecision& decision, std::string_view method, std::string resource,
                     const grpc::Status& status) const {
  std::optional<AuditRecordRow> record = RecordOf(decision, method, std::move(resource));
  if (record) WriteResult(audit_, &*record, status);
}

}  // namespace ldst::gateway
