#include "factors/range_feature_factor.h"

#include <cassert>

namespace sirvio {

bool rangeFeatureResidual(double range_meas, const InverseDepthFeature& f, const LrfBeam& beam,
                          double* residual, Eigen::RowVector3d* J_feature) {
  assert(residual != nullptr);
  if (!(f.rho > 0.0)) return false;
  const Eigen::Vector3d& d = beam.direction_C();
  const double db = d.dot(f.bearing());
  const double predicted = db / f.rho - d.dot(beam.origin_C());
  if (!(predicted > 0.0)) return false;
  *residual = range_meas - predicted;
  if (J_feature) {
    const double inv_rho = 1.0 / f.rho;
    *J_feature << -d.x() * inv_rho, -d.y() * inv_rho, db * inv_rho * inv_rho;
  }
  return true;
}

RangeFeatureInit initRangeFeature(double range, double sigma_range, const LrfBeam& beam,
                                  double sigma_normalized) {
  RangeFeatureInit init;
  if (!(range > 0.0)) return init;
  const Eigen::Vector3d P = beam.pointAt(range);
  if (!(P.z() > 0.0)) return init;
  init.valid = true;
  init.feature = InverseDepthFeature::fromPointInAnchor(P);
  // ∂(P_x/P_z, P_y/P_z, 1/P_z)/∂r with ∂P/∂r = d.
  const Eigen::Vector3d& d = beam.direction_C();
  const double inv_z = 1.0 / P.z();
  const Eigen::Vector3d J_r((d.x() - init.feature.alpha * d.z()) * inv_z,
                            (d.y() - init.feature.beta * d.z()) * inv_z,
                            -d.z() * inv_z * inv_z);
  init.covariance = sigma_range * sigma_range * J_r * J_r.transpose();
  const double var_uv = sigma_normalized * sigma_normalized;
  init.covariance(0, 0) += var_uv;
  init.covariance(1, 1) += var_uv;
  return init;
}

RangeFeatureCostFunction::RangeFeatureCostFunction(double range_meas, double sigma,
                                                   const LrfBeam& beam)
    : range_meas_(range_meas), inv_sigma_(1.0 / sigma), beam_(beam) {
  assert(sigma > 0.0);
}

bool RangeFeatureCostFunction::Evaluate(double const* const* parameters, double* residuals,
                                        double** jacobians) const {
  Eigen::RowVector3d J;
  const bool want = jacobians && jacobians[0];
  double r;
  if (!rangeFeatureResidual(range_meas_, InverseDepthFeature(parameters[0]), beam_, &r,
                            want ? &J : nullptr)) {
    return false;
  }
  residuals[0] = inv_sigma_ * r;
  if (want) Eigen::Map<Eigen::RowVector3d>{jacobians[0]} = inv_sigma_ * J;
  return true;
}

}  // namespace sirvio
