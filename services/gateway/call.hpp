#pragma once
// Internal to the gateway: the handler kit of ldst.v1.TrackerApi. How every handler begins and
// ends a call (CallGate), the answers they share (Invalid, Missing, TooLate) and keyset paging
// (Paginate).
//
// A unary handler is a body run by CallGate::Unary. The gate authorizes the caller (a denial is
// logged and counted), refuses a state-changing call whose deadline passed before it ran
// (TooLate), runs the body and finishes the call with the status the body returns. When the
// method's MethodRule says it changes state, the gate writes the call's audit record with that
// final status, on every outcome: denied, too late, failed, succeeded. A body cannot finish
// the call itself (it only returns a status), so no return path skips the record. A body that
// answers later (ActivateCalibration) takes the call with UnaryCall::Defer(): the PendingCall
// it gets writes the record when it is finished.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "base/result.hpp"
#include "gateway/access_policy.hpp"
#include "gateway/api_util.hpp"
#include "gateway/store.hpp"
#include "service/counters.hpp"
#include "service/log.hpp"

namespace ldst::gateway {

/// INVALID_ARGUMENT with `message` (which names the field).
grpc::Status Invalid(std::string message);
/// NOT_FOUND with `message`.
grpc::Status Missing(std::string message);
/// DEADLINE_EXCEEDED when the call was cancelled or its deadline passed before its handler ran:
/// such a state-changing call changes nothing, its client has already given up. gRPC keeps
/// server deadlines to 1 ms, so a call with a shorter deadline may still run, and one that runs
/// out of time after this check may have changed the store: for the client DEADLINE_EXCEEDED
/// means "outcome unknown", and a retry tells (creates answer ALREADY_EXISTS, deletes NOT_FOUND).
std::optional<grpc::Status> TooLate(const grpc::CallbackServerContext& context);

/// A store write of an API call (`what`, e.g. "CreateReferencePoint") failed: logged
/// (store_write_failed, with the gRPC code) and counted (store_write_failed). Returns the
/// answer: RESOURCE_EXHAUSTED when the store's disk is full (Store::disk_full()), otherwise
/// `status` as ToGrpc maps it.
grpc::Status StoreWriteFailed(const Store& store, service::Counters* counters,
                              service::Logger* logger, std::string_view what, const Status& status);

/// Appends audit records to the store; a failure is logged and counted (audit_records_failed),
/// the call's result stands.
class AuditLog {
 public:
  AuditLog(Store* store, service::Counters* counters, service::Logger* logger)
      : store_(store), counters_(counters), logger_(logger) {}
  /// Fills in the record's id.
  void Write(AuditRecordRow* record) const;

 private:
  Store* store_;
  service::Counters* counters_;
  service::Logger* logger_;
};

/// A state-changing call taken out of its handler to be finished later (UnaryCall::Defer).
/// Finish() writes its audit record with the status, then finishes the call; call it once.
class PendingCall {
 public:
  PendingCall() = default;
  grpc::ServerUnaryReactor* reactor() const { return reactor_; }
  void Finish(const grpc::Status& status);

 private:
  friend class UnaryCall;
  PendingCall(const AuditLog* audit, grpc::ServerUnaryReactor* reactor,
              std::optional<AuditRecordRow> record)
      : audit_(audit), reactor_(reactor), record_(std::move(record)) {}
  const AuditLog* audit_ = nullptr;
  grpc::ServerUnaryReactor* reactor_ = nullptr;
  std::optional<AuditRecordRow> record_;  ///< none: the method changes no state
};

/// What a unary body answers: a status, or "deferred" (it called UnaryCall::Defer()).
class Reply {
 public:
  Reply(grpc::Status status) : status_(std::move(status)) {}  // NOLINT: implicit by design
  Reply(const Status& status) : status_(ToGrpc(status)) {}    // NOLINT: implicit by design
  static Reply Deferred() { return Reply(); }
  bool deferred() const { return !status_.has_value(); }
  const grpc::Status& status() const { return *status_; }

 private:
  Reply() = default;
  std::optional<grpc::Status> status_;
};

class CallGate;

/// One unary call as a body sees it.
class UnaryCall {
 public:
  const AccessDecision& decision() const { return decision_; }
  /// The resource the audit record names (e.g. the run's name once it has an id).
  void set_resource(std::string resource);
  /// Takes the call out of the handler: the body then returns Reply::Deferred() and the
  /// returned PendingCall finishes it.
  PendingCall Defer();

 private:
  friend class CallGate;
  UnaryCall(const CallGate* gate, grpc::CallbackServerContext* context, AccessDecision decision,
            std::optional<AuditRecordRow> record);
  grpc::ServerUnaryReactor* Finish(const grpc::Status& status);

  const CallGate* gate_;
  /// The call's one reactor: CallbackServerContext::DefaultReactor() constructs it anew on each
  /// call (a Finish before a second call would be lost), so it is taken once, here.
  grpc::ServerUnaryReactor* reactor_;
  AccessDecision decision_;
  std::optional<AuditRecordRow> record_;  ///< none: the method changes no state
  bool deferred_ = false;
};

/// Where every call begins: access checks against the gateway's one AccessPolicy, and the audit
/// record of each state-changing call.
class CallGate {
 public:
  CallGate(AccessPolicy policy, AuditLog audit, service::Counters* counters,
           service::Logger* logger)
      : policy_(std::move(policy)), audit_(audit), counters_(counters), logger_(logger) {}

  /// The gateway's one access policy (the web view checks its routes against it too).
  const AccessPolicy& policy() const { return policy_; }
  /// Identifies the caller and checks its role for `method`; a denial is logged with the
  /// identity and counted (access_unauthenticated / access_denied).
  AccessDecision Authorize(grpc::CallbackServerContext* context, std::string_view method) const;

  using Body = std::function<Reply(UnaryCall&)>;
  /// Runs a unary call of `method` on `resource` (the audit record's until the body changes
  /// it) as the file comment says.
  grpc::ServerUnaryReactor* Unary(grpc::CallbackServerContext* context, std::string_view method,
                                  std::string resource, const Body& body) const;

  /// Writes the audit record of a call of `method` answered `status` outside a gRPC handler
  /// (the web view refusing a request before it reaches one), when the method changes state.
  void Audit(const AccessDecision& decision, std::string_view method, std::string resource,
             const grpc::Status& status) const;

 private:
  friend class UnaryCall;
  /// The call's audit record with no result yet; none when `method` changes no state.
  std::optional<AuditRecordRow> RecordOf(const AccessDecision& decision, std::string_view method,
                                         std::string resource) const;

  const AccessPolicy policy_;
  AuditLog audit_;
  service::Counters* counters_;
  service::Logger* logger_;
};

/// A server stream that only reports an error.
template <typename T>
class FailedStream : public grpc::ServerWriteReactor<T> {
 public:
  explicit FailedStream(const grpc::Status& status) { this->Finish(status); }
  void OnDone() override { delete this; }
};

/// A keyset-paged list request: its page_size and page_token, the list's kind and filters
/// (api_util.hpp: EncodePageToken) and how many keys its token carries.
struct PageRequest {
  std::int32_t page_size = 0;
  std::string_view page_token;
  std::string_view kind;
  std::string filter;
  std::size_t key_count = 1;
};

template <typename Row>
struct Page {
  std::vector<Row> rows;
  std::string next_page_token;  ///< "" on the last page
};

/// One page: decodes the token into keys (empty on the first page), fetches up to page size + 1
/// rows after them (`fetch(keys, limit)`), keeps page size and, when there were more, encodes
/// the last kept row's keys (`keys_of(row)`) as the next token. Errors name the field
/// (page_size, page_token) or are the fetch's.
template <typename Row, typename Fetch, typename KeysOf>
Result<Page<Row>> Paginate(const PageRequest& request, Fetch&& fetch, KeysOf&& keys_of) {
  Result<int> size = PageSize(request.page_size);
  if (!size.ok()) return size.status();
  Result<std::vector<std::string>> keys =
      DecodePageToken(request.page_token, request.kind, request.filter, request.key_count);
  if (!keys.ok()) return keys.status();
  Result<std::vector<Row>> rows = fetch(*keys, *size + 1);
  if (!rows.ok()) return rows.status();
  Page<Row> page;
  page.rows = std::move(rows).value();
  if (static_cast<int>(page.rows.size()) > *size) {
    page.rows.resize(static_cast<std::size_t>(*size));
    page.next_page_token = EncodePageToken(request.kind, request.filter, keys_of(page.rows.back()));
  }
  return page;
}

/// keys[i] as an int64 (a page token's key), or `absent` when there are no keys (first page).
Result<std::int64_t> KeyInt(const std::vector<std::string>& keys, std::size_t i,
                            std::int64_t absent = 0);

}  // namespace ldst::gateway
