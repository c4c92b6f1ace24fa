// libFuzzer target: an ldst-calibration config file (ReadCalibrationConfig, then
// ValidateCalibrationConfig).

#include "calibration_service.hpp"
#include "config_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ldst::calibration;
  ldst::fuzz::FuzzServiceConfig<CalibrationConfig>(data, size, ReadCalibrationConfig,
                                                   ValidateCalibrationConfig);
  return 0;
}
