#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <map>
#include <string>

#include "core/types.h"
#include "factors/anchored_inverse_depth.h"

// The EKF's state (docs/ekf.md, "State"): the IMU state, IMU pose clones at image times
// keyed by int64 ns, and SLAM features in anchored inverse depth, each block knowing its
// offset in the error state. As OpenVINS' StateHelper, this class is the one writer of the
// covariance: propagate, augment (clone, feature), transform (re-anchoring), remove
// (marginalization, which for an EKF is deletion of rows and columns) and update. Nothing
// outside does index arithmetic on P.
//
// Error state and boxplus (right perturbations, core/types.h order):
//   IMU     [δp δv δθ δb_g δb_a] (15):  p+δp, v+δv, q⊗Exp(δθ), b_g+δb_g, b_a+δb_a
//   clone   [δp δθ] (6):                 p+δp, R·Exp(δθ)   (factors/pose_manifold.h)
//   feature [δα δβ δρ] (3):              (α, β, ρ) + δ
namespace sirvio {

struct CloneBlock {
  int64_t t_ns = 0;
  Eigen::Isometry3d T_WI = Eigen::Isometry3d::Identity();
  int index = 0;
};

struct FeatureBlock {
  uint64_t track_id = 0;
  InverseDepthFeature f;
  int64_t anchor_ns = 0;  // the clone it is anchored to
  bool is_range_feature = false;
  int index = 0;
};

constexpr int kCloneSize = 6;
constexpr int kFeatureSize = 3;

class EkfState {
 public:
  // A measurement model for update(): whitened residuals r = z − h(x) (unit noise) and
  // their Jacobian H (rows × dim()) at the state `at`; false when it cannot be evaluated.
  using Model = std::function<bool(const EkfState& at, Eigen::MatrixXd* H, Eigen::VectorXd* r)>;

  void reset(const NavState& x, const Matrix15& P);

  int dim() const { return static_cast<int>(P_.rows()); }
  const NavState& imu() const { return imu_; }
  Eigen::Isometry3d T_WI() const;
  // P with every pending propagation applied.
  const Eigen::MatrixXd& covariance() const;
  Matrix15 imuCovariance() const { return covariance().topLeftCorner<15, 15>(); }

  const std::map<int64_t, CloneBlock>& clones() const { return clones_; }
  const std::map<uint64_t, FeatureBlock>& features() const { return features_; }
  const CloneBlock* clone(int64_t t_ns) const;
  const FeatureBlock* feature(uint64_t track_id) const;

  // IMU propagation by one interval: the new IMU mean, its transition Φ and noise Q_d.
  // P_II ← Φ P_II Φᵀ + Q_d at once; the cross-covariances P_I,rest ← Φ P_I,rest are applied
  // with the product of the Φ's when P is next needed (same result, 15×15 work per step).
  void propagate(const NavState& x, const Matrix15& Phi, const Matrix15& Qd);

  // Clone of the current IMU pose at t_ns: x_c = [p_WI, R_WI], an exact copy (J = [I 0 0 0 0;
  // 0 0 I 0 0] on the IMU block, no added noise).
  void addClone(int64_t t_ns);
  void removeClone(int64_t t_ns);

  // Augments a feature x_f = g(x, z) with J_x = ∂g/∂x (3 × dim()) and Q = J_z R J_zᵀ:
  //   P_ff = J_x P J_xᵀ + Q,   P_fx = J_x P.
  void addFeature(const FeatureBlock& block, const Eigen::MatrixXd& J_x, const Eigen::Matrix3d& Q);
  void removeFeature(uint64_t track_id);

  // Replaces a feature by x_f' = g(x) (re-anchoring) with J = ∂x_f'/∂x (3 × dim()):
  // P ← T P Tᵀ, T the identity with the feature's rows replaced by J.
  void transformFeature(uint64_t track_id, const InverseDepthFeature& f, int64_t anchor_ns,
                        const Eigen::MatrixXd& J);

  // (Iterated) EKF update. Rows beyond dim() are first compressed by QR (they are already
  // whitened, so the noise stays I). Each iteration i relinearizes at x_i = x_0 ⊞ δ_i:
  //   K = P Hᵀ (H P Hᵀ + I)⁻¹,   δ_{i+1} = K (r(x_i) + H δ_i);
  // iterations = 1 is the EKF. P ← (I − KH) P (I − KH)ᵀ + K Kᵀ (Joseph, expanded to reuse
  // P Hᵀ), symmetrized.
  // Returns false, changing nothing, when the model fails at the first iteration.
  bool update(const Model& model, int iterations);

  // The error δ with other = this ⊞ δ (same blocks), for tests and the iterated EKF.
  Eigen::VectorXd minus(const EkfState& other) const;
  void plus(const Eigen::VectorXd& delta);

  // Empty when the mean and covariance are finite and P is symmetric positive
  // semi-definite (clones make it singular by construction); the reason otherwise.
  std::string healthProblem() const;

 private:
  void flush() const;
  void removeRows(int index, int size);

  NavState imu_;
  std::map<int64_t, CloneBlock> clones_;
  std::map<uint64_t, FeatureBlock> features_;
  mutable Eigen::MatrixXd P_;
  mutable Matrix15 Phi_pending_ = Matrix15::Identity();
  mutable bool pending_ = false;
  mutable Eigen::MatrixXd work_;  // healthProblem's scratch
};

}  // namespace sirvio
