#include "estimation/assignment.hpp"

#include <algorithm>
#include <functional>
#include <random>

#include <gtest/gtest.h>

namespace ldst::assign {
namespace {

// Exhaustive optimum: every partial matching (each row to a free column or none).
double BruteForce(const Eigen::MatrixXd& cost, const std::vector<double>& leave_row,
                  const std::vector<double>& leave_col) {
  const int n = static_cast<int>(cost.rows()), m = static_cast<int>(cost.cols());
  std::vector<char> taken(static_cast<std::size_t>(m), 0);
  double best = kForbidden;
  std::function<void(int, double)> go = [&](int i, double sum) {
    if (i == n) {
      double total = sum;
      for (int j = 0; j < m; ++j)
        if (!taken[static_cast<std::size_t>(j)]) total += leave_col[static_cast<std::size_t>(j)];
      best = std::min(best, total);
      return;
    }
    go(i + 1, sum + leave_row[static_cast<std::size_t>(i)]);
    for (int j = 0; j < m; ++j) {
      if (taken[static_cast<std::size_t>(j)] || !std::isfinite(cost(i, j))) continue;
      taken[static_cast<std::size_t>(j)] = 1;
      go(i + 1, sum + cost(i, j));
      taken[static_cast<std::size_t>(j)] = 0;
    }
  };
  go(0, 0.0);
  return best;
}

TEST(Assignment, MatchesExhaustiveSearchOnRandomGatedProblems) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 6), m = 1 + static_cast<int>(rng() % 6);
    Eigen::MatrixXd cost(n, m);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) cost(i, j) = u(rng) < 0.3 ? kForbidden : u(rng);
    std::vector<double> leave_row(static_cast<std::size_t>(n)),
        leave_col(static_cast<std::size_t>(m));
    for (double& v : leave_row) v = 0.5 * u(rng);
    for (double& v : leave_col) v = 0.5 * u(rng);
    const Assignment a = Solve(cost, leave_row, leave_col);
    // The reported cost is the cost of the reported matching, and it is the optimum.
    double total = 0.0;
    std::vector<int> seen(static_cast<std::size_t>(m), 0);
    for (int i = 0; i < n; ++i) {
      const int j = a.row_to_col[static_cast<std::size_t>(i)];
      if (j < 0) {
        total += leave_row[static_cast<std::size_t>(i)];
        continue;
      }
      ASSERT_TRUE(std::isfinite(cost(i, j))) << "a forbidden pair was matched, trial " << trial;
      ASSERT_EQ(a.col_to_row[static_cast<std::size_t>(j)], i);
      ++seen[static_cast<std::size_t>(j)];
      total += cost(i, j);
    }
    for (int j = 0; j < m; ++j)
      if (seen[static_cast<std::size_t>(j)] == 0) total += leave_col[static_cast<std::size_t>(j)];
    EXPECT_NEAR(total, a.cost, 1e-9) << "trial " << trial;
    EXPECT_NEAR(total, BruteForce(cost, leave_row, leave_col), 1e-9) << "trial " << trial;
  }
}

TEST(Assignment, LeavesPairsUnmatchedWhenThatIsCheaper) {
  Eigen::MatrixXd cost(2, 2);
  cost << 0.2, kForbidden, 2.0, kForbidden;
  const Assignment a = Solve(cost, {0.5, 0.5}, {0.5, 0.5});
  EXPECT_EQ(a.row_to_col[0], 0);
  EXPECT_EQ(a.row_to_col[1], -1);  // 2.0 > 0.5 + 0.5
  EXPECT_EQ(a.col_to_row[1], -1);
  const Assignment empty = Solve(Eigen::MatrixXd(0, 3), {}, {1.0, 1.0, 1.0});
  EXPECT_EQ(empty.col_to_row, std::vector<int>(3, -1));
  EXPECT_DOUBLE_EQ(empty.cost, 3.0);
}

}  // namespace
}  // namespace ldst::assign
