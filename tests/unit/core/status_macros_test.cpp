// The early-return macros (base/status_macros.hpp).
#include "base/status_macros.hpp"

#include <optional>

#include <gtest/gtest.h>

namespace ldst {
namespace {

Result<int> Half(int x) {
  if (x % 2 != 0) return InvalidArgument("x: odd");
  return x / 2;
}
Status Even(int x) { return x % 2 == 0 ? Status::Ok() : InvalidArgument("x: odd"); }

Result<int> Quarter(int x) {
  LDST_RETURN_IF_ERROR(Even(x));
  LDST_ASSIGN_OR_RETURN(const int half, Half(x));
  int quarter = 0;
  LDST_ASSIGN_OR_RETURN(quarter, Half(half));
  return quarter;
}

Status Emplace(int x, std::optional<int>* out) {
  LDST_EMPLACE_OR_RETURN(*out, Half(x));
  return Status::Ok();
}

TEST(StatusMacros, ReturnTheFirstErrorAndOtherwiseTheValue) {
  EXPECT_EQ(Quarter(8).value(), 2);
  EXPECT_EQ(Quarter(3).status().message(), "x: odd");  // LDST_RETURN_IF_ERROR
  EXPECT_EQ(Quarter(6).status().message(), "x: odd");  // the second LDST_ASSIGN_OR_RETURN
  std::optional<int> out;
  EXPECT_FALSE(Emplace(3, &out).ok());
  EXPECT_FALSE(out.has_value());
  EXPECT_TRUE(Emplace(4, &out).ok());
  EXPECT_EQ(out, 2);
}

}  // namespace
}  // namespace ldst
