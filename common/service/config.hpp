#pragma once
// Service configuration files are read with io::ConfigReader (common/io/config_reader.hpp);
// the members every service shares are checked here.

#include <cstdint>
#include <string>

#include "base/result.hpp"
#include "io/config_reader.hpp"
#include "service/log.hpp"

namespace ldst::service {
using io::ConfigReader;
using io::LoadConfigFile;

/// The members every service config starts with: `<where>.domain` in [0, 230] and
/// `<where>.log_level` one of debug, info, warn, error; the error names the member.
inline Status CheckDomainAndLogLevel(const std::string& where, std::int64_t domain,
                                     const std::string& log_level) {
  if (domain < 0 || domain > 230) return InvalidArgument(where + ".domain: must be in [0, 230]");
  LogLevel level = LogLevel::kInfo;
  if (!ParseLogLevel(log_level, &level)) {
    return InvalidArgument(where + ".log_level: must be debug, info, warn or error, not \"" +
                           log_level + "\"");
  }
  return Status::Ok();
}
}  // namespace ldst::service
