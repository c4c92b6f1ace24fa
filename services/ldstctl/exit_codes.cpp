#include "exit_codes.hpp"

#include "base/grpc_code_names.hpp"

namespace ldst::ctl {

std::string GrpcCodeName(int code) {
  const std::string_view name = ldst::GrpcCodeName(code);
  if (!name.empty()) return std::string(name);
  return "CODE_" + std::to_string(code);
}

int ExitCodeForGrpc(int code) {
  if (code == 0) return kExitOk;
  if (code == 1) return kExitCancelled;
  if (code >= 3 && code <= 16) return code;
  return kExitUnknown;
}

int ReportGrpcError(std::ostream& err, int code, const std::string& message) {
  err << "ERROR " << GrpcCodeName(code) << ": " << message << "\n";
  err.flush();
  return ExitCodeForGrpc(code);
}

}  // namespace ldst::ctl
