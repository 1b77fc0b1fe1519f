#include "motl/core/assignment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace motl {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Hungarian method for n <= m on a finite matrix a (n x m); returns the column of each row.
// Potentials u, v; p[j] = row matched to column j (1-based, 0 = free); way[] for the path.
std::vector<int> hungarian(const Eigen::MatrixXd& a) {
  const int n = static_cast<int>(a.rows());
  const int m = static_cast<int>(a.cols());
  std::vector<double> u(static_cast<std::size_t>(n + 1), 0.0), v(static_cast<std::size_t>(m + 1), 0.0);
  std::vector<int> p(static_cast<std::size_t>(m + 1), 0), way(static_cast<std::size_t>(m + 1), 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(static_cast<std::size_t>(m + 1), kInf);
    std::vector<char> used(static_cast<std::size_t>(m + 1), 0);
    do {
      used[static_cast<std::size_t>(j0)] = 1;
      const int i0 = p[static_cast<std::size_t>(j0)];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        const auto ju = static_cast<std::size_t>(j);
        if (used[ju]) continue;
        const double cur = a(i0 - 1, j - 1) - u[static_cast<std::size_t>(i0)] - v[ju];
        if (cur < minv[ju]) {
          minv[ju] = cur;
          way[ju] = j0;
        }
        if (minv[ju] < delta) {
          delta = minv[ju];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        const auto ju = static_cast<std::size_t>(j);
        if (used[ju]) {
          u[static_cast<std::size_t>(p[ju])] += delta;
          v[ju] -= delta;
        } else {
          minv[ju] -= delta;
        }
      }
      j0 = j1;
    } while (p[static_cast<std::size_t>(j0)] != 0);
    do {
      const int j1 = way[static_cast<std::size_t>(j0)];
      p[static_cast<std::size_t>(j0)] = p[static_cast<std::size_t>(j1)];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> row_to_col(static_cast<std::size_t>(n), -1);
  for (int j = 1; j <= m; ++j) {
    if (p[static_cast<std::size_t>(j)] != 0) row_to_col[static_cast<std::size_t>(p[static_cast<std::size_t>(j)] - 1)] = j - 1;
  }
  return row_to_col;
}

}  // namespace

Assignment optimal_assignment(const Eigen::MatrixXd& cost) {
  const auto rows = cost.rows();
  const auto cols = cost.cols();
  Assignment result(static_cast<std::size_t>(rows), -1);
  if (rows == 0 || cols == 0) return result;
  // Shift feasible costs to >= 0 (ln|S| makes them negative) and price infeasible entries above
  // any sum of min(rows, cols) feasible ones.
  double lo = kInf;
  double hi = -kInf;
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index j = 0; j < cols; ++j) {
      if (std::isfinite(cost(i, j))) {
        lo = std::min(lo, cost(i, j));
        hi = std::max(hi, cost(i, j));
      }
    }
  }
  if (!std::isfinite(lo)) return result;
  const double big = (hi - lo + 1.0) * static_cast<double>(std::min(rows, cols) + 1);
  const bool transpose = rows > cols;
  Eigen::MatrixXd a = transpose ? Eigen::MatrixXd(cost.transpose()) : cost;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) a(i, j) = std::isfinite(a(i, j)) ? a(i, j) - lo : big;
  }
  const std::vector<int> match = hungarian(a);
  for (std::size_t k = 0; k < match.size(); ++k) {
    if (match[k] < 0) continue;
    const auto r = transpose ? static_cast<Eigen::Index>(match[k]) : static_cast<Eigen::Index>(k);
    const auto c = transpose ? static_cast<Eigen::Index>(k) : static_cast<Eigen::Index>(match[k]);
    if (std::isfinite(cost(r, c))) result[static_cast<std::size_t>(r)] = static_cast<int>(c);
  }
  return result;
}

Assignment greedy_assignment(const Eigen::MatrixXd& cost) {
  Assignment result(static_cast<std::size_t>(cost.rows()), -1);
  std::vector<char> row_used(static_cast<std::size_t>(cost.rows()), 0);
  std::vector<char> col_used(static_cast<std::size_t>(cost.cols()), 0);
  for (;;) {
    double best = kInf;
    Eigen::Index bi = -1;
    Eigen::Index bj = -1;
    for (Eigen::Index i = 0; i < cost.rows(); ++i) {
      if (row_used[static_cast<std::size_t>(i)]) continue;
      for (Eigen::Index j = 0; j < cost.cols(); ++j) {
        if (!col_used[static_cast<std::size_t>(j)] && cost(i, j) < best) {
          best = cost(i, j);
          bi = i;
          bj = j;
        }
      }
    }
    if (bi < 0) return result;
    result[static_cast<std::size_t>(bi)] = static_cast<int>(bj);
    row_used[static_cast<std::size_t>(bi)] = 1;
    col_used[static_cast<std::size_t>(bj)] = 1;
  }
}

double assignment_cost(const Eigen::MatrixXd& cost, const Assignment& assignment) {
  double sum = 0.0;
  for (std::size_t i = 0; i < assignment.size(); ++i) {
    if (assignment[i] >= 0) sum += cost(static_cast<Eigen::Index>(i), assignment[i]);
  }
  return sum;
}

}  // namespace motl
