#include "backend_ekf/feature_init.h"

#include "factors/range_feature_factor.h"

namespace sirvio {

bool initializePlanarFeature(EkfState* state, uint64_t track_id, const Eigen::Vector2d& z,
                             int64_t anchor_ns, const Eigen::Isometry3d& T_IC,
                             const LrfBeam& beam, double sigma_z, const DepthPrior& prior) {
  const CloneBlock* anchor = state->clone(anchor_ns);
  if (!anchor) return false;
  Eigen::MatrixXd J_x = Eigen::MatrixXd::Zero(kFeatureSize, state->dim());
  Eigen::Matrix<double, 3, 2> J_z = Eigen::Matrix<double, 3, 2>::Zero();
  J_z.topRows<2>().setIdentity();
  Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
  double rho;
  if (prior.kind == DepthPrior::Kind::kConstant) {
    rho = prior.rho0;
    Q(2, 2) = prior.sigma_rho * prior.sigma_rho;
  } else {
    const std::optional<double> range =
        prior.kind == DepthPrior::Kind::kLrfPlane ? std::optional<double>(prior.range)
                                                  : std::nullopt;
    const PlaneDepth d =
        planeInverseDepth(anchor->T_WI, T_IC, z, prior.ground_height_W, range, beam);
    if (!d.valid) return false;
    rho = d.rho;
    J_x.block<1, 6>(2, anchor->index) = d.J_pose;
    // The pose prior's ground plane is only known through the prior itself: its height error
    // is the prior's altitude error, so the altitude above it says nothing about p_z and the
    // feature takes no correlation with the position (else every new feature would measure
    // the altitude against a plane the filter wrongly believes exact, and scale would become
    // observable without the LRF).
    if (!range) J_x.block<1, 3>(2, anchor->index).setZero();
    J_z.row(2) = d.J_z;
    const double sigma_plane = prior.depth_sigma_ratio * rho;
    Q(2, 2) = sigma_plane * sigma_plane + d.J_range * d.J_range * prior.sigma_range *
                                              prior.sigma_range * (range ? 1.0 : 0.0);
  }
  Q += sigma_z * sigma_z * J_z * J_z.transpose();
  FeatureBlock block;
  block.track_id = track_id;
  block.f = InverseDepthFeature(z.x(), z.y(), rho);
  block.anchor_ns = anchor_ns;
  state->addFeature(block, J_x, Q);
  return true;
}

bool initializeRangeFeature(EkfState* state, uint64_t track_id, double range, int64_t anchor_ns,
                            const LrfBeam& beam, double sigma_range, double sigma_z) {
  if (!state->clone(anchor_ns)) return false;
  const RangeFeatureInit init = initRangeFeature(range, sigma_range, beam, sigma_z);
  if (!init.valid) return false;
  FeatureBlock block;
  block.track_id = track_id;
  block.f = init.feature;
  block.anchor_ns = anchor_ns;
  block.is_range_feature = true;
  state->addFeature(block, Eigen::MatrixXd::Zero(kFeatureSize, state->dim()), init.covariance);
  return true;
}

}  // namespace sirvio
