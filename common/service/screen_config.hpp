#pragma once
// The "observations" member of a service config that receives Observations (positioning,
// calibration, gateway): the options of msg::ObservationScreen.
//
//   "observations": {"trackers": ["tracker-1", ...], "max_future_s": 86400, "max_trackers": 4096}
//
// trackers: the allow-list of tracker ids (empty or absent: any id, at most max_trackers of them);
// max_future_s: how far (seconds) a stamp may be ahead of this host's clock, [0, 31622400].

#include <string>

#include "base/result.hpp"
#include "io/config_reader.hpp"
#include "messages/observation_screen.hpp"

namespace ldst::service {

/// Reads `config`'s "observations" member, if present, into `options`; errors name
/// "<where>.observations.<member>".
Status ReadScreenConfig(io::ConfigReader& config, const std::string& where,
                        msg::ScreenOptions* options);
/// Range checks; errors name "<where>.observations.<member>".
Status ValidateScreenConfig(const msg::ScreenOptions& options, const std::string& where);
/// The lines of a config's --help text for the member.
const char* ScreenConfigHelp();

}  // namespace ldst::service
