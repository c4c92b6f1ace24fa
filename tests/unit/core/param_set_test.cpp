// Parameter sets (model/param_set.hpp): names, +/- edits of a base set, and their errors.
#include "model/param_set.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace ldst {
namespace {

std::string MessageOf(const Result<std::vector<Param>>& r) { return r.status().message(); }

TEST(ParamSet, PlainNamesReplaceTheBaseAndChangesEditIt) {
  const std::vector<Param> base = DefaultParams(AttitudeModel::kTilt);
  EXPECT_EQ(ResolveParamSet({"alpha_rad", "psi_e_rad"}, base, "p").value(),
            (std::vector<Param>{Param::kPsiE, Param::kAlpha}));  // Param order, not given order
  const std::vector<Param> widened =
      ResolveParamSet({"+range_bias_m", "-psi_n_rad"}, base, "p").value();
  EXPECT_EQ(widened, (std::vector<Param>{Param::kPsiE, Param::kPsiU, Param::kAlpha, Param::kGamma,
                                         Param::kRangeBias}));
}

TEST(ParamSet, EveryMistakeNamesTheFieldAndTheItem) {
  const std::vector<Param> base = DefaultParams(AttitudeModel::kPaper);
  const struct {
    std::vector<std::string> items;
    const char* message;
  } cases[] = {
      {{}, "p: an empty list leaves no parameter to estimate"},
      {{"psi_q_rad"}, "p[0]: unknown parameter \"psi_q_rad\""},
      {{"psi_e_rad", "+alpha_rad"}, "p[1]: mix of a list and +/- items (\"+alpha_rad\")"},
      {{"+alpha_rad", "psi_e_rad"}, "p[1]: mix of a list and +/- items (\"psi_e_rad\")"},
      {{"psi_e_rad", ""}, "p[1]: empty parameter name"},
      {{"+"}, "p[0]: empty parameter name"},
      {{"alpha_rad", "alpha_rad"}, "p[1]: names \"alpha_rad\" twice"},
      {{"-psi_e_rad", "-psi_u_rad", "-alpha_rad"}, "p: leaves no parameter to estimate"},
  };
  for (const auto& c : cases) {
    const Result<std::vector<Param>> r = ResolveParamSet(c.items, base, "p");
    ASSERT_FALSE(r.ok()) << c.message;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(MessageOf(r).rfind(c.message, 0), 0u) << MessageOf(r);
  }
}

TEST(ParamSet, SplitTrimsAndKeepsEmptyItems) {
  EXPECT_EQ(SplitParamList("a, b ,c"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(SplitParamList(""), (std::vector<std::string>{""}));
  EXPECT_EQ(SplitParamList("a,"), (std::vector<std::string>{"a", ""}));
}

}  // namespace
}  // namespace ldst
