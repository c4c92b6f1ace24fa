#include "estimation/assignment.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace ldst::assign {

Assignment Solve(const Eigen::MatrixXd& cost, const std::vector<double>& leave_row,
                 const std::vector<double>& leave_col) {
  const int n = static_cast<int>(cost.rows()), m = static_cast<int>(cost.cols());
  assert(static_cast<int>(leave_row.size()) == n && static_cast<int>(leave_col.size()) == m);
  Assignment out;
  out.row_to_col.assign(static_cast<std::size_t>(n), -1);
  out.col_to_row.assign(static_cast<std::size_t>(m), -1);
  const int size = n + m;
  if (size == 0) return out;
  // A finite stand-in for "forbidden", larger than any feasible total: the all-unmatched
  // assignment is always feasible, so no optimum uses it.
  double total_leave = 1.0;
  for (double v : leave_row) total_leave += v;
  for (double v : leave_col) total_leave += v;
  const double blocked = 1e6 * total_leave + 1e6;
  auto at = [&](int i, int j) -> double {
    if (i < n && j < m) {
      const double c = cost(i, j);
      return std::isfinite(c) ? std::min(c, blocked) : blocked;
    }
    if (i < n) return j - m == i ? leave_row[static_cast<std::size_t>(i)] : blocked;
    if (j < m) return i - n == j ? leave_col[static_cast<std::size_t>(j)] : blocked;
    return 0.0;
  };
  // 1-based arrays with column 0 as the virtual start of each augmenting path.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(static_cast<std::size_t>(size) + 1, 0.0),
      v(static_cast<std::size_t>(size) + 1, 0.0);
  std::vector<int> row_of(static_cast<std::size_t>(size) + 1, 0),
      way(static_cast<std::size_t>(size) + 1, 0);
  std::vector<double> min_to(static_cast<std::size_t>(size) + 1);
  std::vector<char> used(static_cast<std::size_t>(size) + 1);
  for (int i = 1; i <= size; ++i) {
    row_of[0] = i;
    int j0 = 0;
    std::fill(min_to.begin(), min_to.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[static_cast<std::size_t>(j0)] = 1;
      const int i0 = row_of[static_cast<std::size_t>(j0)];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= size; ++j) {
        if (used[static_cast<std::size_t>(j)]) continue;
        const double reduced =
            at(i0 - 1, j - 1) - u[static_cast<std::size_t>(i0)] - v[static_cast<std::size_t>(j)];
        if (reduced < min_to[static_cast<std::size_t>(j)]) {
          min_to[static_cast<std::size_t>(j)] = reduced;
          way[static_cast<std::size_t>(j)] = j0;
        }
        if (min_to[static_cast<std::size_t>(j)] < delta) {
          delta = min_to[static_cast<std::size_t>(j)];
          j1 = j;
        }
      }
      for (int j = 0; j <= size; ++j) {
        if (used[static_cast<std::size_t>(j)]) {
          u[static_cast<std::size_t>(row_of[static_cast<std::size_t>(j)])] += delta;
          v[static_cast<std::size_t>(j)] -= delta;
        } else {
          min_to[static_cast<std::size_t>(j)] -= delta;
        }
      }
      j0 = j1;
    } while (row_of[static_cast<std::size_t>(j0)] != 0);
    do {
      const int j1 = way[static_cast<std::size_t>(j0)];
      row_of[static_cast<std::size_t>(j0)] = row_of[static_cast<std::size_t>(j1)];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= size; ++j) {
    const int i = row_of[static_cast<std::size_t>(j)] - 1, c = j - 1;
    out.cost += at(i, c);
    if (i < n && c < m) {
      out.row_to_col[static_cast<std::size_t>(i)] = c;
      out.col_to_row[static_cast<std::size_t>(c)] = i;
    }
  }
  // A pair left at the stand-in cost was never allowed: unmatch it (cannot happen at an
  // optimum; kept so a forbidden pair is never reported as matched).
  for (int i = 0; i < n; ++i) {
    const int c = out.row_to_col[static_cast<std::size_t>(i)];
    if (c >= 0 && !(at(i, c) < blocked)) {
      out.row_to_col[static_cast<std::size_t>(i)] = -1;
      out.col_to_row[static_cast<std::size_t>(c)] = -1;
    }
  }
  return out;
}

}  // namespace ldst::assign
