#include "backend_sliding/covariance_recovery.h"

#include <ceres/crs_matrix.h>

#include <Eigen/QR>

namespace sirvio {

NewestCovariance newestStateCovariance(ceres::Problem& problem, WindowState& window) {
  NewestCovariance out;
  WindowFrame& newest = window.newest();
  ceres::Problem::EvaluateOptions eo;
  for (auto& [track, f] : window.features) eo.parameter_blocks.push_back(f.block);
  for (auto& [id, f] : window.frames)
    if (id != newest.frame) {
      eo.parameter_blocks.push_back(f.pose);
      eo.parameter_blocks.push_back(f.speed_bias);
    }
  eo.parameter_blocks.push_back(newest.pose);
  eo.parameter_blocks.push_back(newest.speed_bias);
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(eo, nullptr, nullptr, nullptr, &crs)) {
    out.failure = "a factor cannot be evaluated at the solution";
    return out;
  }
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) J(r, crs.cols[k]) = crs.values[k];
  const Eigen::VectorXd norms = J.colwise().norm();
  if (!(norms.minCoeff() > 0.0) || !norms.allFinite() || J.rows() < J.cols()) {
    out.failure = "information matrix singular (a state or feature without information)";
    return out;
  }
  const Eigen::VectorXd d = norms.cwiseInverse();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(J * d.asDiagonal());
  const int n = static_cast<int>(J.cols());
  const Eigen::Matrix<double, 15, 15> R_nn =
      qr.matrixQR().block(n - 15, n - 15, 15, 15).triangularView<Eigen::Upper>();
  if (!(R_nn.diagonal().cwiseAbs().minCoeff() >
        1e-12 * qr.matrixQR().diagonal().cwiseAbs().maxCoeff())) {
    out.failure = "information matrix not positive definite (rank-deficient Jacobian)";
    return out;
  }
  const Eigen::Matrix<double, 15, 15> R_inv =
      R_nn.triangularView<Eigen::Upper>().solve(Eigen::Matrix<double, 15, 15>::Identity());
  const Eigen::Matrix<double, 15, 1> d_n = d.tail(15);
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
