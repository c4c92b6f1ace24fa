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

/// The highest DDS domain id every service and tool accepts. Cyclone DDS 0.10 creates a participant
/// up to domain 232 (its default port mapping gives domain d the unicast ports 7400 + 250 d + 10
/// and + 11, within 65535 up to 232; 233 is refused: "resulting port numbers (65660, 65661) are
/// out of range"), but its DDS Security governance takes domain ids 0-230 only (the DDS Security
/// spec's range; deploy/security/make-pki.sh governs 0-230), so 231 and 232 would run plain and
/// fail secured: 230 is the bound that holds in every configuration.
inline constexpr std::int64_t kMaxDomainId = 230;

/// The members every service config starts with: `<where>.domain` in [0, kMaxDomainId] and
/// `<where>.log_level` one of debug, info, warn, error; the error names the member.
inline Status CheckDomainAndLogLevel(const std::string& where, std::int64_t domain,
                                     const std::string& log_level) {
  if (domain < 0 || domain > kMaxDomainId)
    return InvalidArgument(where + ".domain: must be in [0, " + std::to_string(kMaxDomainId) + "]");
  LogLevel level = LogLevel::kInfo;
  if (!ParseLogLevel(log_level, &level)) {
    return InvalidArgument(where + ".log_level: must be debug, info, warn or error, not \"" +
                           log_level + "\"");
  }
  return Status::Ok();
}
}  // namespace ldst::service
