#pragma once
// What ldstctl's commands share: the CLI11 subcommand tree they register into (one group per
// resource, one verb per method), the flags of every command, the session a verb runs with
// (output format, deadlines, the stub), and the paging, naming and printing helpers.
// Each group registers its verbs in its own file (trackers.cpp, reference_points.cpp, runs.cpp,
// calibrations.cpp, positions.cpp, health.cpp); ldstctl.cpp builds the tree and dispatches.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "base/exit_codes.hpp"
#include "connection.hpp"
#include "exit_codes.hpp"
#include "ldst/v1/ldst.grpc.pb.h"
#include "output.hpp"

namespace ldst::ctl {

using Stub = v1::TrackerApi::Stub;
using Nanos = std::chrono::nanoseconds;

struct Env {
  std::ostream& out;
  std::ostream& err;
  bool err_is_terminal;
};

/// The values of the flags every command takes (--server, --deadline, --format, TLS).
struct CommonFlags {
  ConnectionOptions connection;
  std::string deadline;
  std::string format = "table";
  bool tls = false;
  bool insecure = false;
};

/// What a verb runs with once its flags are parsed and the channel is open.
struct Session {
  Env env;
  const CLI::App* verb = nullptr;  ///< the verb given: Given() asks it
  ConnectionOptions connection;
  Format format = Format::kTable;
  std::optional<Nanos> deadline;         ///< unary calls
  std::optional<Nanos> stream_deadline;  ///< streams and waits
  std::unique_ptr<Stub> stub;
  std::string bearer_token;  ///< from --token-file; "" = none

  /// Whether the flag ("--tracker") or positional ("ID") was given on the command line.
  bool Given(const std::string& name) const { return verb->count(name) > 0; }
};

using RunFn = std::function<int(Session&)>;

inline const std::set<Format> kListFormats = {Format::kTable, Format::kJson, Format::kCsv};
inline const std::set<Format> kPositionFormats = {Format::kTable, Format::kJson, Format::kCsv,
                                                  Format::kGeoJson};

/// The command tree: groups (`runs`) holding verbs (`create`), each run by its function.
class Commands {
 public:
  explicit Commands(CLI::App& root) : root_(root) {}

  /// A group of verbs; `summary` is its line in `ldstctl --help`.
  CLI::App* Group(const std::string& name, const std::string& summary);
  /// A verb of `group`: `summary` for the lists, `description` for its --help. Its own flags
  /// are added to the returned app by the caller; the flags of every command come with it.
  CLI::App* Verb(CLI::App* group, const std::string& name, const std::string& summary,
                 const std::string& description, RunFn run,
                 const std::set<Format>& formats = kListFormats);
  /// Runs the verb the command line chose: its format, deadline and channel, then its function.
  int RunChosen(Env env) const;
  /// "  runs create              start a calibration run ..." for every verb.
  std::string Listing() const;

 private:
  struct Entry {
    CLI::App* verb;
    std::string words;
    std::string summary;
    RunFn run;
    std::set<Format> formats;
  };
  CLI::App& root_;
  CommonFlags common_;
  std::vector<Entry> entries_;
};

void AddTrackerCommands(Commands& commands);
void AddReferencePointCommands(Commands& commands);
void AddRunCommands(Commands& commands);
void AddNetworkRunCommands(Commands& commands);
void AddCalibrationCommands(Commands& commands);
void AddPositionCommands(Commands& commands);
void AddHealthCommands(Commands& commands);
void AddAuditCommands(Commands& commands);
void AddGapCommands(Commands& commands);

/// Prints "ldstctl: <message>" and returns kExitUsage.
int UsageError(Session& s, const Status& status);

/// Paging of a List method: --page-size, --page-token, --all.
struct Paging {
  std::int32_t page_size = 0;
  std::string page_token;
  bool all = false;
};
void AddPagingFlags(CLI::App& verb, Paging* paging);

/// "trackers/T" from "T" or "trackers/T".
std::string TrackerName(const std::string& text);
/// "referencePoints/R" from "R" or "referencePoints/R".
std::string ReferencePointName(const std::string& text);
/// "trackers/t/<collection>/<id>" from a full name, or from an id and --tracker.
Result<std::string> ChildName(const std::string& text, const std::string& tracker,
                              const std::string& collection);
/// "more results: --page-token T (or --all)" on stderr when there are more pages.
void NoteMorePages(Session& s, const std::string& token);

/// Sets a call's deadline (now + `deadline`, none when unset) and the session's bearer token.
inline void PrepareCall(grpc::ClientContext& context, const Session& s,
                        std::optional<Nanos> deadline) {
  ApplyDeadline(context, deadline);
  if (!s.bearer_token.empty()) context.AddMetadata("authorization", "Bearer " + s.bearer_token);
}

/// One unary call with the session's deadline. kExitOk, or the failure printed as
/// "ERROR <CODE>: message" and its exit code.
template <typename Request, typename Response, typename Method>
int Call(Session& s, Method method, const Request& request, Response* response) {
  grpc::ClientContext context;
  PrepareCall(context, s, s.deadline);
  const grpc::Status status = (s.stub.get()->*method)(&context, request, response);
  return status.ok() ? kExitOk : ReportGrpcError(s.env.err, status);
}

/// Fetches one page, or every page with `all`, of a List method; items accumulate in one
/// response whose next_page_token is the last page's.
template <typename Response, typename Request, typename Method>
grpc::Status FetchPages(Session& s, Request request, const Paging& paging, Method method,
                        Response* merged) {
  request.set_page_size(paging.page_size);
  request.set_page_token(paging.page_token);
  std::set<std::string> seen_tokens;
  for (;;) {
    grpc::ClientContext context;
    PrepareCall(context, s, s.deadline);
    Response page;
    grpc::Status status = (s.stub.get()->*method)(&context, request, &page);
    if (!status.ok()) return status;
    const std::string token = page.next_page_token();
    merged->MergeFrom(page);
    merged->set_next_page_token(token);
    if (!paging.all || token.empty()) return grpc::Status::OK;
    if (!seen_tokens.insert(token).second)
      return grpc::Status(grpc::StatusCode::INTERNAL,
                          "the server returned page token '" + token + "' twice");
    request.set_page_token(token);
  }
}

/// Prints a list of resources in the session's format.
template <typename Item, typename CellsFn>
void PrintList(Session& s, const google::protobuf::Message& response,
               const google::protobuf::RepeatedPtrField<Item>& items, const std::string& next_token,
               CellsFn cells) {
  if (s.format == Format::kJson) {
    s.env.out << MessageJson(response, true) << "\n";
    return;
  }
  std::vector<std::vector<Cell>> records;
  for (const Item& item : items) records.push_back(cells(item));
  const Rows rows = MakeRows(records, cells(Item{}), s.format == Format::kTable);
  s.env.out << (s.format == Format::kCsv ? RenderCsv(rows) : RenderTable(rows));
  NoteMorePages(s, next_token);
}

/// Prints one resource: detail view, a one-row CSV, or JSON.
template <typename Item, typename CellsFn, typename DetailFn>
void PrintOne(Session& s, const Item& item, CellsFn cells, DetailFn detail) {
  switch (s.format) {
    case Format::kJson:
      s.env.out << MessageJson(item, true) << "\n";
      return;
    case Format::kCsv:
      s.env.out << RenderCsv(MakeRows({cells(item)}, cells(Item{}), false));
      return;
    default:
      s.env.out << detail(item);
  }
}

/// Calls a Get-like method on the resource `name` and prints it (PrintOne).
template <typename Request, typename Resource, typename Method, typename CellsFn, typename DetailFn>
int GetAndPrint(Session& s, const std::string& name, Method method, CellsFn cells,
                DetailFn detail) {
  Request request;
  request.set_name(name);
  Resource resource;
  if (int code = Call(s, method, request, &resource); code != kExitOk) return code;
  PrintOne(s, resource, cells, detail);
  return kExitOk;
}

/// Lists every page of a List method (FetchPages) and prints it (PrintList).
template <typename Response, typename Request, typename Method, typename CellsFn, typename ItemsFn>
int ListAndPrint(Session& s, const Request& request, const Paging& paging, Method method,
                 ItemsFn items, CellsFn cells) {
  Response response;
  grpc::Status status = FetchPages(s, request, paging, method, &response);
  if (!status.ok()) return ReportGrpcError(s.env.err, status);
  PrintList(s, response, items(response), response.next_page_token(), cells);
  return kExitOk;
}

/// The "list" verb of a collection under trackers/{tracker} (ListCalibrationRuns,
/// ListPositionGaps): --tracker (default "-", every tracker) and the paging flags; it lists every
/// page asked for and prints it (ListAndPrint).
template <typename Request, typename Response, typename Method, typename ItemsFn, typename CellsFn>
CLI::App* AddTrackerListVerb(Commands& commands, CLI::App* group, const std::string& summary,
                             const std::string& description, Method method, ItemsFn items,
                             CellsFn cells) {
  auto tracker = std::make_shared<std::string>("-");
  auto paging = std::make_shared<Paging>();
  CLI::App* list = commands.Verb(group, "list", summary, description, [=](Session& s) {
    Request request;
    request.set_parent(TrackerName(*tracker));
    return ListAndPrint<Response>(s, request, *paging, method, items, cells);
  });
  list->add_option("--tracker", *tracker, "tracker id or name; - = every tracker (default)");
  AddPagingFlags(*list, paging.get());
  return list;
}

}  // namespace ldst::ctl
