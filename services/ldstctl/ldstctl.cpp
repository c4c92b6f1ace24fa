#include "ldstctl.hpp"

#include "cli/command_line.hpp"
#include "command.hpp"

namespace ldst::ctl {
namespace {

constexpr const char* kFlagsAndExitCodes =
    "\nflags of every command:\n"
    "  --server HOST:PORT   gateway address (default 127.0.0.1:50051)\n"
    "  --deadline D         per-call deadline: 10s, 500ms, 2m, none (default 10s; streams and\n"
    "                       waits: none unless given)\n"
    "  --format F           table (default), json, csv; geojson for positions\n"
    "  --tls | --insecure   TLS or plaintext (default: plaintext on loopback, TLS elsewhere)\n"
    "  --ca-cert, --client-cert, --client-key, --server-name   TLS files and name (imply --tls)\n"
    "  --page-size, --page-token, --all                        paging of list and query\n\n"
    "exit codes:\n"
    "  0 ok; 1 failure without a gRPC status; 2 bad usage (nothing sent); 130 interrupted\n"
    "  3..16 the gRPC status code: 3 INVALID_ARGUMENT, 4 DEADLINE_EXCEEDED, 5 NOT_FOUND,\n"
    "  6 ALREADY_EXISTS, 7 PERMISSION_DENIED, 8 RESOURCE_EXHAUSTED, 9 FAILED_PRECONDITION,\n"
    "  10 ABORTED, 11 OUT_OF_RANGE, 12 UNIMPLEMENTED, 13 INTERNAL, 14 UNAVAILABLE, 15 "
    "DATA_LOSS,\n"
    "  16 UNAUTHENTICATED; 17 CANCELLED; 18 UNKNOWN. Errors print \"ERROR <CODE>: message\".\n\n"
    "`ldstctl <group> <verb> --help` documents each command.";

// The whole command tree under `app`: every group and verb with its flags.
void Build(CLI::App& app, Commands& commands) {
  cli::Configure(app);
  app.require_subcommand(1);
  AddTrackerCommands(commands);
  AddReferencePointCommands(commands);
  AddRunCommands(commands);
  AddCalibrationCommands(commands);
  AddPositionCommands(commands);
  AddHealthCommands(commands);
  AddAuditCommands(commands);
  AddGapCommands(commands);
  AddNetworkRunCommands(commands);
  app.footer("commands:\n" + commands.Listing() + kFlagsAndExitCodes);
}

constexpr const char* kDescription =
    "The command-line client of the lds-tracker gateway (gRPC API ldst.v1.TrackerApi).";

}  // namespace

std::string Usage() {
  CLI::App app(kDescription, "ldstctl");
  Commands commands(app);
  Build(app, commands);
  return app.help();
}

int RunLdstctl(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err,
               bool err_is_terminal) {
  if (argv.size() < 2) {  // no command: the usage, as an error
    err << Usage();
    return kExitUsage;
  }
  CLI::App app(kDescription, "ldstctl");
  Commands commands(app);
  Build(app, commands);
  std::vector<std::string> args(argv.begin() + 1, argv.end());
  if (args.size() == 1 && args[0] == "help") args[0] = "--help";
  if (std::optional<int> code = cli::Parse(app, args, out, err)) return *code;
  return commands.RunChosen(Env{out, err, err_is_terminal});
}

}  // namespace ldst::ctl
