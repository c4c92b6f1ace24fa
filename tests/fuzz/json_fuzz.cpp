// libFuzzer target: text through io::ParseJson.
// Properties: an error is an InvalidArgument with a message; a parsed value written by WriteJson
// (compact and indented) parses back to an equal value (the exact round trip json.hpp promises).

#include "fuzz_check.hpp"
#include "io/json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ldst;
  Result<io::JsonValue> value = io::ParseJson(fuzz::AsText(data, size));
  if (!value.ok()) {
    LDST_FUZZ_CHECK(value.status().code() == StatusCode::kInvalidArgument, "InvalidArgument");
    LDST_FUZZ_CHECK(!value.status().message().empty(), "an error says where and why");
    return 0;
  }
  for (int indent : {0, 2}) {
    Result<io::JsonValue> again = io::ParseJson(io::WriteJson(*value, indent));
    LDST_FUZZ_CHECK(again.ok(), "written JSON parses");
    LDST_FUZZ_CHECK(*again == *value, "written JSON parses to the same value");
  }
  return 0;
}
