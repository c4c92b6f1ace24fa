// libFuzzer target: an ldst-calibration config file (ReadCalibrationConfig, then
// ValidateCalibrationConfig). Properties: a rejection names the member; an accepted config's
// durations fit a clock reading in int64 ns (fuzz::FitsClockNs).

#include "calibration_service.hpp"
#include "config_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ldst::calibration;
  using ldst::fuzz::FitsClockNs;
  ldst::fuzz::FuzzServiceConfig<CalibrationConfig>(
      data, size, ReadCalibrationConfig, [](const CalibrationConfig& config) {
        const ldst::Status valid = ValidateCalibrationConfig(config);
        if (valid.ok()) {
          LDST_FUZZ_CHECK(FitsClockNs(config.default_timeout_ms), "default_timeout_ms fits");
          LDST_FUZZ_CHECK(FitsClockNs(config.progress_interval_ms), "progress_interval_ms fits");
          LDST_FUZZ_CHECK(FitsClockNs(config.status_period_ms), "status_period_ms fits");
        }
        return valid;
      });
  return 0;
}
