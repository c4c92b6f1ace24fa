#pragma once
// The gateway store's file (store.hpp): its schema, version 7, and the migration of the files
// older versions wrote.

#include <cstdint>
#include <string>
#include <string_view>

#include "base/result.hpp"
#include "sqlite/sqlite.hpp"

namespace ldst::gateway {

/// PRAGMA user_version of the files this build writes.
inline constexpr int kStoreSchemaVersion = 7;

/// calibration_runs.kind: a run of one tracker, or a network run.
inline constexpr std::string_view kSingleRunKind = "single";
inline constexpr std::string_view kNetworkRunKind = "network";

/// Opens the store's file at `path`, creating it: refuses a file that is not a gateway store of
/// a version this build reads (sqlite::CheckStoreFile; the file is left as it is), migrates one
/// of versions 1 to 6 to version 7 in one transaction, and creates what is missing. Returns the
/// connection (durable; `max_pages` as sqlite::Database::Open).
Result<sqlite::Database> OpenStoreFile(const std::string& path, std::int64_t max_pages);

}  // namespace ldst::gateway
