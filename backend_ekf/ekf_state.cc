#include "backend_ekf/ekf_state.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <cassert>
#include <vector>

#include "core/so3.h"

namespace sirvio {

namespace ei = error_index;

void EkfState::reset(const NavState& x, const Matrix15& P) {
  imu_ = x;
  clones_.clear();
  features_.clear();
  P_ = P;
  Phi_pending_.setIdentity();
  pending_ = false;
}

Eigen::Isometry3d EkfState::T_WI() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = imu_.q_WI.toRotationMatrix();
  T.translation() = imu_.p_WI;
  return T;
}

const Eigen::MatrixXd& EkfState::covariance() const {
  flush();
  return P_;
}

const CloneBlock* EkfState::clone(int64_t t_ns) const {
  auto it = clones_.find(t_ns);
  return it == clones_.end() ? nullptr : &it->second;
}

const FeatureBlock* EkfState::feature(uint64_t track_id) const {
  auto it = features_.find(track_id);
  return it == features_.end() ? nullptr : &it->second;
}

void EkfState::flush() const {
  if (!pending_) return;
  const int rest = dim() - 15;
  if (rest > 0) {
    const Eigen::MatrixXd cross = Phi_pending_ * P_.topRightCorner(15, rest);
    P_.topRightCorner(15, rest) = cross;
    P_.bottomLeftCorner(rest, 15) = cross.transpose();
  }
  Phi_pending_.setIdentity();
  pending_ = false;
}

void EkfState::propagate(const NavState& x, const Matrix15& Phi, const Matrix15& Qd) {
  imu_ = x;
  Matrix15 P_II = Phi * P_.topLeftCorner<15, 15>() * Phi.transpose() + Qd;
  P_.topLeftCorner<15, 15>() = 0.5 * (P_II + P_II.transpose());
  Phi_pending_ = Phi * Phi_pending_;
  pending_ = true;
}

void EkfState::addClone(int64_t t_ns) {
  assert(!clones_.count(t_ns));
  flush();
  const int n = dim();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(kCloneSize, n);
  J.block<3, 3>(0, ei::kPosition).setIdentity();
  J.block<3, 3>(3, ei::kRotation).setIdentity();
  const Eigen::MatrixXd JP = J * P_;
  P_.conservativeResize(n + kCloneSize, n + kCloneSize);
  P_.bottomLeftCorner(kCloneSize, n) = JP;
  P_.topRightCorner(n, kCloneSize) = JP.transpose();
  P_.bottomRightCorner(kCloneSize, kCloneSize) = JP * J.transpose();
  clones_[t_ns] = CloneBlock{t_ns, T_WI(), n};
}

void EkfState::removeRows(int index, int size) {
  flush();
  const int n = dim();
  const int tail = n - index - size;
  Eigen::MatrixXd P(n - size, n - size);
  P.topLeftCorner(index, index) = P_.topLeftCorner(index, index);
  P.topRightCorner(index, tail) = P_.topRightCorner(index, tail);
  P.bottomLeftCorner(tail, index) = P_.bottomLeftCorner(tail, index);
  P.bottomRightCorner(tail, tail) = P_.bottomRightCorner(tail, tail);
  P_.swap(P);
  for (auto& [t, c] : clones_)
    if (c.index > index) c.index -= size;
  for (auto& [id, f] : features_)
    if (f.index > index) f.index -= size;
}

void EkfState::removeClone(int64_t t_ns) {
  auto it = clones_.find(t_ns);
  assert(it != clones_.end());
  for (const auto& [id, f] : features_) assert(f.anchor_ns != t_ns);
  const int index = it->second.index;
  clones_.erase(it);
  removeRows(index, kCloneSize);
}

void EkfState::addFeature(const FeatureBlock& block, const Eigen::MatrixXd& J_x,
                          const Eigen::Matrix3d& Q) {
  assert(!features_.count(block.track_id));
  assert(clones_.count(block.anchor_ns));
  flush();
  const int n = dim();
  assert(J_x.rows() == kFeatureSize && J_x.cols() == n);
  const Eigen::MatrixXd JP = J_x * P_;
  P_.conservativeResize(n + kFeatureSize, n + kFeatureSize);
  P_.bottomLeftCorner(kFeatureSize, n) = JP;
  P_.topRightCorner(n, kFeatureSize) = JP.transpose();
  const Eigen::Matrix3d P_ff = JP * J_x.transpose() + Q;
  P_.bottomRightCorner<kFeatureSize, kFeatureSize>() = 0.5 * (P_ff + P_ff.transpose());
  FeatureBlock f = block;
  f.index = n;
  features_[f.track_id] = f;
}

void EkfState::removeFeature(uint64_t track_id) {
  auto it = features_.find(track_id);
  assert(it != features_.end());
  const int index = it->second.index;
  features_.erase(it);
  removeRows(index, kFeatureSize);
}

void EkfState::transformFeature(uint64_t track_id, const InverseDepthFeature& f,
                                int64_t anchor_ns, const Eigen::MatrixXd& J) {
  auto it = features_.find(track_id);
  assert(it != features_.end() && clones_.count(anchor_ns));
  flush();
  const int k = it->second.index;
  assert(J.rows() == kFeatureSize && J.cols() == dim());
  // T P Tᵀ with T = I except rows k..k+2 = J: only the feature's rows and columns change.
  const Eigen::MatrixXd JP = J * P_;  // new rows
  const Eigen::Matrix3d P_ff = JP * J.transpose();
  P_.middleRows(k, kFeatureSize) = JP;
  P_.middleCols(k, kFeatureSize) = JP.transpose();
  P_.block<kFeatureSize, kFeatureSize>(k, k) = 0.5 * (P_ff + P_ff.transpose());
  it->second.f = f;
  it->second.anchor_ns = anchor_ns;
}

void EkfState::plus(const Eigen::VectorXd& d) {
  assert(d.size() == dim());
  imu_.p_WI += d.segment<3>(ei::kPosition);
  imu_.v_WI += d.segment<3>(ei::kVelocity);
  imu_.q_WI = so3::plus(imu_.q_WI, d.segment<3>(ei::kRotation));
  imu_.b_g += d.segment<3>(ei::kGyroBias);
  imu_.b_a += d.segment<3>(ei::kAccelBias);
  for (auto& [t, c] : clones_) {
    c.T_WI.translation() += d.segment<3>(c.index);
    c.T_WI.linear() = so3::normalizeRotation(c.T_WI.linear() * so3::Exp(d.segment<3>(c.index + 3)));
  }
  for (auto& [id, f] : features_)
    f.f = InverseDepthFeature(f.f.vector() + d.segment<3>(f.index));
}

Eigen::VectorXd EkfState::minus(const EkfState& other) const {
  Eigen::VectorXd d(dim());
  d.segment<3>(ei::kPosition) = other.imu_.p_WI - imu_.p_WI;
  d.segment<3>(ei::kVelocity) = other.imu_.v_WI - imu_.v_WI;
  d.segment<3>(ei::kRotation) = so3::minus(other.imu_.q_WI, imu_.q_WI);
  d.segment<3>(ei::kGyroBias) = other.imu_.b_g - imu_.b_g;
  d.segment<3>(ei::kAccelBias) = other.imu_.b_a - imu_.b_a;
  for (const auto& [t, c] : clones_) {
    const CloneBlock& o = other.clones_.at(t);
    d.segment<3>(c.index) = o.T_WI.translation() - c.T_WI.translation();
    d.segment<3>(c.index + 3) = so3::Log(Eigen::Matrix3d(c.T_WI.linear().transpose() * o.T_WI.linear()));
  }
  for (const auto& [id, f] : features_)
    d.segment<3>(f.index) = other.features_.at(id).f.vector() - f.f.vector();
  return d;
}

bool EkfState::update(const Model& model, int iterations) {
  flush();
  const int n = dim();
  Eigen::MatrixXd H;
  Eigen::VectorXd r;
  if (!model(*this, &H, &r) || H.rows() == 0) return false;
  EkfState x0_copy;
  const bool iterate = iterations > 1;
  if (iterate) x0_copy = *this;
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd K, PHt, S;
  for (int i = 0; i < iterations; ++i) {
    if (i > 0) {
      EkfState at = x0_copy;
      at.plus(delta);
      if (!model(at, &H, &r)) break;
    }
    Eigen::VectorXd y = r + H * delta;
    Eigen::MatrixXd Hc = H;
    if (Hc.rows() > n) {
      // Whitened rows: Qᵀ[H y] keeps the information; the top n rows suffice.
      Eigen::MatrixXd A(Hc.rows(), n + 1);
      A << Hc, y;
      Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
      const Eigen::MatrixXd R = qr.matrixQR().topRows(n).triangularView<Eigen::Upper>();
      Hc = R.leftCols(n);
      y = R.col(n);
    }
    // H is sparse (a feature touches its anchor, the observer and itself): P Hᵀ from the
    // columns where H is non-zero only.
    std::vector<int> cols;
    for (int j = 0; j < n; ++j)
      if (Hc.col(j).squaredNorm() > 0.0) cols.push_back(j);
    Eigen::MatrixXd Hs(Hc.rows(), cols.size()), Ps(n, cols.size());
    for (size_t k = 0; k < cols.size(); ++k) {
      Hs.col(k) = Hc.col(cols[k]);
      Ps.col(k) = P_.col(cols[k]);
    }
    PHt = Ps * Hs.transpose();
    S = Hc * PHt;
    S.diagonal().array() += 1.0;
    K = Eigen::LLT<Eigen::MatrixXd>(S).solve(PHt.transpose()).transpose();
    delta = K * y;
    H = Hc;
  }
  // Joseph form (I − KH) P (I − KH)ᵀ + K R Kᵀ with R = I, expanded so that L = P Hᵀ and S
  // are reused:  P − K Lᵀ − L Kᵀ + K S Kᵀ = P + (K S − L) Kᵀ − K Lᵀ, accumulated into P
  // without an N×N temporary; then symmetrized in place.
  const Eigen::MatrixXd M = K * S - PHt;
  P_.noalias() += M * K.transpose();
  P_.noalias() -= K * PHt.transpose();
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < j; ++i) P_(i, j) = P_(j, i) = 0.5 * (P_(i, j) + P_(j, i));
  if (iterate) {
    imu_ = x0_copy.imu_;
    clones_ = x0_copy.clones_;
    features_ = x0_copy.features_;
  }
  plus(delta);
  return true;
}

std::string EkfState::healthProblem() const {
  flush();
  if (!imu_.p_WI.allFinite() || !imu_.v_WI.allFinite() || !imu_.q_WI.coeffs().allFinite() ||
      !imu_.b_g.allFinite() || !imu_.b_a.allFinite())
    return "non-finite IMU state";
  if (!P_.allFinite()) return "non-finite covariance";
  if ((P_.diagonal().array() <= 0.0).any()) return "covariance with a non-positive variance";
  // Every block's own covariance must be positive definite (the IMU block always receives
  // process noise, clones and features their own uncertainty).
  auto pd = [&](int index, int size) {
    return Eigen::LLT<Eigen::MatrixXd>(P_.block(index, index, size, size)).info() ==
           Eigen::Success;
  };
  if (!pd(0, 15)) return "IMU covariance not positive definite";
  for (const auto& [t, c] : clones_)
    if (!pd(c.index, kCloneSize)) return "clone covariance not positive definite";
  for (const auto& [id, f] : features_)
    if (!pd(f.index, kFeatureSize))
      return "feature " + std::to_string(id) + " covariance not positive definite";
  // The whole P is singular by construction (a clone is an exact copy of the IMU pose), so
  // an LDLT's pivots are not a reliable test (pivoting on a singular matrix can leave large
  // negative pivots while every eigenvalue is ≥ −ε). The test is scale-free: the correlation
  // matrix C = D^-1/2 P D^-1/2 plus 1e-9·I must have a Cholesky factor, which fails exactly
  // when C has an eigenvalue below −1e-9.
  const Eigen::VectorXd s = P_.diagonal().cwiseSqrt().cwiseInverse();
  work_.resize(dim(), dim());  // reused between calls: no N×N allocation per frame
  work_.noalias() = s.asDiagonal() * P_ * s.asDiagonal();
  work_.diagonal().array() += 1e-9;
  if (Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>>(work_).info() != Eigen::Success)
    return "covariance not positive semi-definite";
  return {};
}

}  // namespace sirvio
