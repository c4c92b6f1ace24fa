#pragma once
// Linear assignment (docs/model.md section 12.2): the minimum-cost matching of rows to columns
// in which any row or column may also stay unmatched at a price of its own, and some pairs are
// forbidden (outside a gate).
//
// Method: the problem is squared up to (n + m) x (n + m) (row i may take its own "unmatched"
// column at leave_row[i], column j its own "unmatched" row at leave_col[j], dummy with dummy at
// 0), then solved by shortest augmenting paths with dual potentials (the augmentation phase of
// Jonker and Volgenant, 1987, without their column-reduction start), O((n + m)^3). The result
// is an optimum of the squared-up problem, so of the original one.

#include <limits>
#include <vector>

#include <Eigen/Core>

namespace ldst::assign {

/// A pair cost that forbids the pair.
inline constexpr double kForbidden = std::numeric_limits<double>::infinity();

struct Assignment {
  std::vector<int> row_to_col;  ///< -1: row unmatched
  std::vector<int> col_to_row;  ///< -1: column unmatched
  double cost = 0.0;            ///< matched pair costs plus the unmatched prices paid
};

/// cost: n x m, finite or kForbidden (a NaN counts as forbidden); leave_row (size n) and
/// leave_col (size m): finite, >= 0, the price of leaving that row or column unmatched. A pair
/// is matched only when that is cheaper overall than leaving both. Sizes that do not agree are
/// a programming error (asserted).
Assignment Solve(const Eigen::MatrixXd& cost, const std::vector<double>& leave_row,
                 const std::vector<double>& leave_col);

}  // namespace ldst::assign
