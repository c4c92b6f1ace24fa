// libFuzzer target: CSV text through io::ParseObservationsCsv.
// Properties: every row returned passes the documented row checks (finite numbers, tracker_id
// set, lat_deg in [-90, 90], range_m > 0, sigmas >= 0); the report accounts for every row; the
// rows written back by FormatObservationsCsv read back as the same number of rows.

#include <cmath>
#include <vector>

#include "csv_fuzz_checks.hpp"

namespace {

using namespace ldst;

void CheckRow(const Observation& o) {
  LDST_FUZZ_CHECK(std::isfinite(o.stamp_s), "stamp_s finite");
  LDST_FUZZ_CHECK(!o.tracker_id.empty(), "tracker_id set");
  LDST_FUZZ_CHECK(std::isfinite(o.observer.lat_deg) && std::abs(o.observer.lat_deg) <= 90.0,
                  "lat_deg in [-90, 90]");
  LDST_FUZZ_CHECK(std::isfinite(o.observer.lon_deg) && std::isfinite(o.observer.height_m),
                  "lon_deg, height_m finite");
  LDST_FUZZ_CHECK(std::isfinite(o.attitude.heading_rad) && std::isfinite(o.attitude.pitch_rad) &&
                      std::isfinite(o.attitude.roll_rad),
                  "angles finite");
  LDST_FUZZ_CHECK(std::isfinite(o.range_m) && o.range_m > 0.0, "range_m > 0");
  LDST_FUZZ_CHECK(o.sigma.position_m >= 0.0 && o.sigma.range_m >= 0.0, "sigmas >= 0");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const SightingSigmas defaults;
  io::ReadReport report;
  Result<std::vector<Observation>> rows =
      io::ParseObservationsCsv(fuzz::AsText(data, size), defaults, &report, "fuzz");
  if (!rows.ok()) {
    LDST_FUZZ_CHECK(!rows.status().message().empty(), "a failed read says why");
    return 0;
  }
  fuzz::CheckReport(report, rows->size());
  for (const Observation& o : *rows) CheckRow(o);
  io::ReadReport again;
  Result<std::vector<Observation>> reread =
      io::ParseObservationsCsv(io::FormatObservationsCsv(*rows), defaults, &again, "written");
  LDST_FUZZ_CHECK(reread.ok() && reread->size() == rows->size() && again.rows_skipped == 0,
                  "written rows read back");
  return 0;
}
