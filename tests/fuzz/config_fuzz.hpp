#pragma once
// The shared body of the config-file targets: text -> io::ParseJson -> the service's reader ->
// its validation, as RunServiceMain does it. Property: every rejection is an error with a message
// (it names the member; the unit tests check the wording).

#include <string>

#include "fuzz_check.hpp"
#include "io/json.hpp"

namespace ldst::fuzz {

template <typename Config, typename Read, typename Validate>
void FuzzServiceConfig(const std::uint8_t* data, std::size_t size, Read read, Validate validate) {
  Result<io::JsonValue> json = io::ParseJson(AsText(data, size));
  if (!json.ok()) return;  // json_fuzz covers the parser
  Config config;
  const Status read_status = read(*json, &config);
  if (!read_status.ok()) {
    LDST_FUZZ_CHECK(!read_status.message().empty(), "a bad member is named");
    return;
  }
  const Status valid = validate(config);
  LDST_FUZZ_CHECK(valid.ok() || !valid.message().empty(), "a bad value is named");
}

}  // namespace ldst::fuzz
