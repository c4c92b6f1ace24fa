#include "command.hpp"

#include <algorithm>

#include "options.hpp"

namespace ldst::ctl {
namespace {

constexpr Nanos kDefaultDeadline = std::chrono::seconds(10);
constexpr const char* kCommonGroup = "Flags of every command";

void AddCommonFlags(CLI::App& verb, CommonFlags* common) {
  ConnectionOptions& c = common->connection;
  auto add = [&verb](const char* name, std::string& value, const char* help) {
    verb.add_option(name, value, help)->group(kCommonGroup);
  };
  add("--server", c.server, "gateway address host:port");
  add("--deadline", common->deadline,
      "per-call deadline (10s, 500ms, 2m, none); default 10s for calls, none for streams and "
      "waits");
  add("--format", common->format, "output: table, json, csv (geojson: positions only)");
  verb.add_flag("--tls", common->tls, "use TLS (the default for a non-loopback server)")
      ->group(kCommonGroup);
  verb.add_flag("--insecure", common->insecure, "use plaintext (the default for a loopback server)")
      ->group(kCommonGroup);
  add("--ca-cert,--tls-ca", c.ca_cert_path,
      "PEM root certificates to verify the server (implies --tls)");
  add("--client-cert,--tls-cert", c.client_cert_path,
      "PEM client certificate for mutual TLS (with --client-key)");
  add("--client-key,--tls-key", c.client_key_path, "PEM private key of --client-cert");
  add("--token-file", c.token_file,
      "file whose first line is the bearer token sent with every call (never the token itself "
      "on the command line)");
  add("--server-name", c.server_name, "name expected in the server's certificate (implies --tls)");
}

// The session of the chosen verb: format, deadlines, channel. kExitUsage (printed) when a
// common flag is wrong.
int Prepare(const CommonFlags& common, const std::set<Format>& formats, Session& s) {
  Result<Format> format = ParseFormat(common.format);
  if (!format.ok()) return UsageError(s, format.status());
  if (!formats.count(*format))
    return UsageError(s, InvalidArgument("--format " + common.format + " is not available here"));
  s.format = *format;
  s.deadline = kDefaultDeadline;
  if (s.Given("--deadline")) {
    Result<std::optional<Nanos>> deadline = ParseDuration(common.deadline, "--deadline");
    if (!deadline.ok()) return UsageError(s, deadline.status());
    s.deadline = *deadline;
    s.stream_deadline = *deadline;
  }
  if (common.tls && common.insecure)
    return UsageError(s, InvalidArgument("--tls and --insecure exclude each other"));
  s.connection = common.connection;
  if (common.tls) s.connection.security = ConnectionOptions::Security::kTls;
  if (common.insecure) s.connection.security = ConnectionOptions::Security::kInsecure;
  if (!s.connection.token_file.empty()) {
    Result<std::string> token = ReadTokenFile(s.connection.token_file);
    if (!token.ok()) return UsageError(s, token.status());
    s.bearer_token = std::move(token).value();
  }
  Result<std::shared_ptr<grpc::Channel>> channel = MakeChannel(s.connection);
  if (!channel.ok()) return UsageError(s, channel.status());
  s.stub = v1::TrackerApi::NewStub(*channel);
  return kExitOk;
}

}  // namespace

CLI::App* Commands::Group(const std::string& name, const std::string& summary) {
  CLI::App* group = root_.add_subcommand(name, summary);
  group->require_subcommand(1);
  return group;
}

CLI::App* Commands::Verb(CLI::App* group, const std::string& name, const std::string& summary,
                         const std::string& description, RunFn run,
                         const std::set<Format>& formats) {
  CLI::App* verb = group->add_subcommand(name, description);
  AddCommonFlags(*verb, &common_);
  entries_.push_back({verb, group->get_name() + " " + name, summary, std::move(run), formats});
  return verb;
}

int Commands::RunChosen(Env env) const {
  for (const Entry& entry : entries_) {
    if (!entry.verb->parsed()) continue;
    Session session{env, entry.verb, {}, Format::kTable, std::nullopt, std::nullopt, nullptr, {}};
    if (int code = Prepare(common_, entry.formats, session); code != kExitOk) return code;
    return entry.run(session);
  }
  env.err << "ldstctl: no command given (see ldstctl --help)\n";
  return kExitUsage;
}

std::string Commands::Listing() const {
  std::string text;
  for (const Entry& entry : entries_) {
    std::string words = entry.words;
    words.resize(std::max<std::size_t>(words.size() + 2, 26), ' ');
    text += "  " + words + entry.summary + "\n";
  }
  return text;
}

int UsageError(Session& s, const Status& status) {
  s.env.err << "ldstctl: " << status.message() << "\n";
  return kExitUsage;
}

void AddPagingFlags(CLI::App& verb, Paging* paging) {
  verb.add_option("--page-size", paging->page_size,
                  "results per page (0 = the server's default, at most 1000)")
      ->check(CLI::Range(0, 2147483647));
  verb.add_option("--page-token", paging->page_token,
                  "continue from a previous page's next_page_token");
  verb.add_flag("--all", paging->all, "follow next_page_token and print every page");
}

std::string TrackerName(const std::string& text) {
  return text.rfind("trackers/", 0) == 0 ? text : "trackers/" + text;
}

std::string ReferencePointName(const std::string& text) {
  return text.rfind("referencePoints/", 0) == 0 ? text : "referencePoints/" + text;
}

Result<std::string> ChildName(const std::string& text, const std::string& tracker,
                              const std::string& collection) {
  if (text.find('/') != std::string::npos) return text;
  if (tracker.empty())
    return InvalidArgument("give a full name (trackers/T/" + collection + "/" + text +
                           ") or --tracker T");
  return TrackerName(tracker) + "/" + collection + "/" + text;
}

void NoteMorePages(Session& s, const std::string& token) {
  if (!token.empty()) s.env.err << "more results: --page-token " << token << " (or --all)\n";
}

}  // namespace ldst::ctl
