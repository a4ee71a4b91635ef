#include "backend_ekf/slam_update.h"

#include <Eigen/Cholesky>

#include "factors/reprojection_factor.h"

namespace sirvio {

bool reprojectionRows(const EkfState& state, uint64_t track_id, const Eigen::Vector2d& z,
                      int64_t observer_ns, const Eigen::Isometry3d& T_IC, double sigma_z,
                      Eigen::Vector2d* r, Eigen::Matrix<double, 2, Eigen::Dynamic>* H) {
  const FeatureBlock* f = state.feature(track_id);
  const CloneBlock* obs = state.clone(observer_ns);
  if (!f || !obs) return false;
  H->setZero(2, state.dim());
  Matrix23 J_f;
  if (f->anchor_ns == observer_ns) {
    *r = anchorReprojectionResidual(z, f->f, &J_f);
  } else {
    const CloneBlock* anchor = state.clone(f->anchor_ns);
    Matrix26 J_a, J_j;
    if (!anchor ||
        !reprojectionResidual(z, f->f, anchor->T_WI, obs->T_WI, T_IC, r, &J_a, &J_j, &J_f))
      return false;
    H->middleCols<6>(anchor->index) = J_a;
    H->middleCols<6>(obs->index) = J_j;
  }
  H->middleCols<3>(f->index) = J_f;
  // The residual is z − h, so the Kalman step needs ∂h/∂x = −∂r/∂x.
  *H = -*H / sigma_z;
  *r /= sigma_z;
  return true;
}

SlamUpdateResult slamUpdate(EkfState* state, const std::vector<Observation>& obs,
                            int64_t observer_ns, const Eigen::Isometry3d& T_IC, double sigma_z,
                            double gate_chi2, int iekf_iter) {
  SlamUpdateResult result;
  const Eigen::MatrixXd& P = state->covariance();
  std::vector<const Observation*> used;
  for (const Observation& o : obs) {
    const FeatureBlock* f = state->feature(o.track_id);
    if (!f || f->anchor_ns == observer_ns) continue;
    Eigen::Vector2d r;
    Eigen::Matrix<double, 2, Eigen::Dynamic> H;
    if (!reprojectionRows(*state, o.track_id, o.uv, observer_ns, T_IC, sigma_z, &r, &H)) {
      ++result.invalid;
      result.invalid_ids.push_back(o.track_id);
      continue;
    }
    // H P Hᵀ over the three blocks the rows touch (anchor, observer, feature).
    std::vector<int> cols;
    for (int j = 0; j < H.cols(); ++j)
      if (H.col(j).squaredNorm() > 0.0) cols.push_back(j);
    Eigen::Matrix<double, 2, Eigen::Dynamic> Hs(2, cols.size());
    Eigen::MatrixXd Ps(cols.size(), cols.size());
    for (size_t a = 0; a < cols.size(); ++a) {
      Hs.col(a) = H.col(cols[a]);
      for (size_t b = 0; b < cols.size(); ++b) Ps(a, b) = P(cols[a], cols[b]);
    }
    Eigen::Matrix2d S = Hs * Ps * Hs.transpose();
    S.diagonal().array() += 1.0;
    const double d2 = r.dot(S.llt().solve(r));
    if (!(d2 <= gate_chi2)) {
      ++result.gated;
      continue;
    }
    used.push_back(&o);
  }
  if (used.empty()) return result;
  const EkfState::Model model = [&](const EkfState& at, Eigen::MatrixXd* H, Eigen::VectorXd* r) {
    H->setZero(2 * used.size(), at.dim());
    r->resize(2 * used.size());
    for (size_t i = 0; i < used.size(); ++i) {
      Eigen::Vector2d ri;
      Eigen::Matrix<double, 2, Eigen::Dynamic> Hi;
      if (!reprojectionRows(at, used[i]->track_id, used[i]->uv, observer_ns, T_IC, sigma_z, &ri,
                            &Hi))
        return false;
      H->middleRows<2>(2 * i) = Hi;
      r->segment<2>(2 * i) = ri;
    }
    return true;
  };
  if (state->update(model, iekf_iter))
    result.accepted = static_cast<int>(used.size());
  else
    result.invalid += static_cast<int>(used.size());
  return result;
}

}  // namespace sirvio
