// libFuzzer target: an ldst-positioning config file (ReadPositioningConfig, then
// ValidatePositioningConfig).

#include "config_fuzz.hpp"
#include "positioning_service.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ldst::positioning;
  ldst::fuzz::FuzzServiceConfig<PositioningConfig>(data, size, ReadPositioningConfig,
                                                   ValidatePositioningConfig);
  return 0;
}
