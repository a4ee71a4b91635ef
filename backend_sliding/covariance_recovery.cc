#include "backend_sliding/covariance_recovery.h"

#include <ceres/crs_matrix.h>

#include <glog/logging.h>

#include <Eigen/QR>
#include <algorithm>
#include <numeric>
#include <vector>

namespace sirvio {
namespace {

// R of the QR of J (m × n, m ≥ n) whose rows are sorted by their first non-zero column, in
// panels of columns [starts[k], starts[k+1]): a panel's Householder reflections act only on
// the unfinished rows that are non-zero in it, and a row takes part only from its first
// column on. The window's Jacobian is a staircase (a reprojection row starts at its
// feature, an IMU row at its link's first state, and the newest state's columns come last),
// so this does a fraction of a dense QR's work. R is the dense QR's up to the signs
// of its rows. Returns false when a panel has fewer rows than columns (rank-deficient J).
bool staircaseR(Eigen::MatrixXd& J, const std::vector<int>& first_column,
                const std::vector<int>& starts) {
  const int m = static_cast<int>(J.rows()), n = static_cast<int>(J.cols());
  int entered = 0;  // rows [0, entered) have their first column before the panel's end
  for (size_t k = 0; k + 1 < starts.size(); ++k) {
    const int c0 = starts[k], c1 = starts[k + 1], w = c1 - c0;
    while (entered < m && first_column[entered] < c1) ++entered;
    // Rows c0.. are unfinished: gather those non-zero in the panel at the top.
    int active = c0;
    for (int r = c0; r < entered; ++r)
      if (!J.block(r, c0, 1, w).isZero(0.0)) {
        // Unfinished rows are zero left of c0 (earlier panels cleared them).
        if (r != active) J.block(r, c0, 1, n - c0).swap(J.block(active, c0, 1, n - c0));
        ++active;
      }
    const int rows = active - c0;
    if (rows < w) return false;
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(J.block(c0, c0, rows, w));
    // The reflections mix only these rows, so a later column zero in all of them stays zero:
    // Qᵀ goes to the runs of columns where some row is non-zero (a feature's rows touch the
    // few states that see it). Each column's arithmetic is the same as over the whole block.
    for (int c = c1; c < n;) {
      if (J.block(c0, c, rows, 1).isZero(0.0)) {
        ++c;
        continue;
      }
      int end = c + 1;
      while (end < n && !J.block(c0, end, rows, 1).isZero(0.0)) ++end;
      J.block(c0, c, rows, end - c).applyOnTheLeft(qr.householderQ().adjoint());
      c = end;
    }
    J.block(c0, c0, rows, w) = qr.matrixQR().triangularView<Eigen::Upper>();
  }
  return true;
}

}  // namespace

WindowSquareRoot windowSquareRoot(ceres::Problem& problem, WindowState& window,
                                  const std::vector<ceres::ResidualBlockId>& residuals) {
  WindowSquareRoot out;
  WindowFrame& newest = window.newest();
  ceres::Problem::EvaluateOptions eo;
  eo.residual_blocks = residuals;
  // Panels: one per feature, one per older state (pose and speed-bias together), the newest
  // state last.
  std::vector<int> starts = {0};
  int next = 0;  // tangent offset of the next block
  auto add = [&](double* block) {
    out.column[block] = next;
    eo.parameter_blocks.push_back(block);
    next += problem.ParameterBlockTangentSize(block);
  };
  for (auto& [track, f] : window.features) {
    add(f.block);
    starts.push_back(next);
  }
  for (auto& [id, f] : window.frames)
    if (id != newest.frame) {
      add(f.pose);
      add(f.speed_bias);
      starts.push_back(next);
    }
  add(newest.pose);
  add(newest.speed_bias);
  starts.push_back(next);
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(eo, nullptr, nullptr, nullptr, &crs)) {
    out.failure = "a factor cannot be evaluated at the solution";
    return out;
  }
  const int m = crs.num_rows, n = crs.num_cols;
  if (n != starts.back()) {
    out.failure = "covariance: the Jacobian's columns do not match the window's blocks";
    return out;
  }
  // Column scales D: unit column norms.
  Eigen::VectorXd norms = Eigen::VectorXd::Zero(n);
  std::vector<int> first_column(m, n);
  for (int r = 0; r < m; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) {
      norms[crs.cols[k]] += crs.values[k] * crs.values[k];
      if (crs.values[k] != 0.0) first_column[r] = std::min(first_column[r], crs.cols[k]);
    }
  norms = norms.cwiseSqrt();
  if (!(norms.minCoeff() > 0.0) || !norms.allFinite() || m < n) {
    out.failure = "information matrix singular (a state or feature without information)";
    return out;
  }
  out.d = norms.cwiseInverse();
  std::vector<int> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return first_column[a] < first_column[b]; });
  Eigen::MatrixXd JD = Eigen::MatrixXd::Zero(m, n);
  std::vector<int> sorted_first(m);
  for (int i = 0; i < m; ++i) {
    const int r = order[i];
    sorted_first[i] = first_column[r];
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k)
      JD(i, crs.cols[k]) = crs.values[k] * out.d[crs.cols[k]];
  }
  if (!staircaseR(JD, sorted_first, starts)) {
    out.failure = "information matrix not positive definite (rank-deficient Jacobian)";
    return out;
  }
  out.R = JD.topRows(n).triangularView<Eigen::Upper>();
  out.ok = true;
  return out;
}

double WindowSquareRoot::marginalVariance(const Eigen::RowVectorXd& j) const {
  const Eigen::VectorXd y =
      R.transpose().triangularView<Eigen::Lower>().solve(d.cwiseProduct(j.transpose()));
  return y.squaredNorm();
}

NewestCovariance newestStateCovariance(ceres::Problem& problem, WindowState& window) {
  NewestCovariance out;
  const WindowSquareRoot root = windowSquareRoot(problem, window);
  if (!root.ok) {
    out.failure = root.failure;
    return out;
  }
  const int n = static_cast<int>(root.R.cols());
  const double max_pivot = root.R.diagonal().cwiseAbs().maxCoeff();
  const Eigen::Matrix<double, 15, 15> R_nn = root.R.block(n - 15, n - 15, 15, 15);
  if (!(R_nn.diagonal().cwiseAbs().minCoeff() > 1e-12 * max_pivot)) {
    VLOG(1) << "sliding: newest-state pivots " << R_nn.diagonal().transpose() << " of max "
            << max_pivot;
    out.failure = "information matrix not positive definite (rank-deficient Jacobian)";
    return out;
  }
  const Eigen::Matrix<double, 15, 15> R_inv =
      R_nn.triangularView<Eigen::Upper>().solve(Eigen::Matrix<double, 15, 15>::Identity());
  const Eigen::Matrix<double, 15, 1> d_n = root.d.tail(15);
  Matrix15 P_block = d_n.asDiagonal() * (R_inv * R_inv.transpose()) * d_n.asDiagonal();
  P_block = 0.5 * (P_block + P_block.transpose()).eval();
  out.covariance = blockToErrorOrder(P_block);
  if (!out.covariance.allFinite() || out.covariance.diagonal().minCoeff() <= 0.0) {
    out.failure = "newest-state covariance not positive";
    return out;
  }
  out.ok = true;
  return out;
}

}  // namespace sirvio
