// libFuzzer target: CSV text through io::ParseReferencesCsv.
// Properties: every point returned passes the documented row checks (reference_id set and unique,
// lat_deg in [-90, 90], numbers finite, sigma_m >= 0); the report accounts for every row; the
// points written back by FormatReferencesCsv read back as the same points (ids in order).

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "csv_fuzz_checks.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ldst;
  io::ReadReport report;
  Result<std::vector<ReferencePoint>> rows =
      io::ParseReferencesCsv(fuzz::AsText(data, size), &report, "fuzz");
  if (!rows.ok()) {
    LDST_FUZZ_CHECK(!rows.status().message().empty(), "a failed read says why");
    return 0;
  }
  fuzz::CheckReport(report, rows->size());
  std::set<std::string> ids;
  for (const ReferencePoint& p : *rows) {
    LDST_FUZZ_CHECK(!p.reference_id.empty(), "reference_id set");
    LDST_FUZZ_CHECK(ids.insert(p.reference_id).second, "reference_id unique");
    LDST_FUZZ_CHECK(std::isfinite(p.position.lat_deg) && std::abs(p.position.lat_deg) <= 90.0,
                    "lat_deg in [-90, 90]");
    LDST_FUZZ_CHECK(std::isfinite(p.position.lon_deg) && std::isfinite(p.position.height_m),
                    "lon_deg, height_m finite");
    LDST_FUZZ_CHECK(std::isfinite(p.sigma_m) && p.sigma_m >= 0.0, "sigma_m >= 0");
  }
  io::ReadReport again;
  Result<std::vector<ReferencePoint>> reread =
      io::ParseReferencesCsv(io::FormatReferencesCsv(*rows), &again, "written");
  LDST_FUZZ_CHECK(reread.ok() && reread->size() == rows->size() && again.rows_skipped == 0,
                  "written points read back");
  for (std::size_t i = 0; reread.ok() && i < rows->size(); ++i)
    LDST_FUZZ_CHECK((*reread)[i].reference_id == (*rows)[i].reference_id, "ids read back");
  return 0;
}
