#include "eval/initial_state.h"

#include <cmath>
#include <random>

#include "core/so3.h"

namespace sirvio {

namespace {

constexpr double kDegree = M_PI / 180.0;

void setBiasBlocks(const InitOptions& o, Matrix15* P) {
  namespace ei = error_index;
  P->diagonal().segment<3>(ei::kGyroBias).setConstant(o.gyro_bias_sigma * o.gyro_bias_sigma);
  P->diagonal().segment<3>(ei::kAccelBias).setConstant(o.accel_bias_sigma * o.accel_bias_sigma);
}

}  // namespace

InitialState truthPrior(const NavState& truth, const InitOptions& o) {
  namespace ei = error_index;
  Matrix15 P = Matrix15::Zero();
  P.diagonal().segment<3>(ei::kPosition).setConstant(std::pow(o.truth_position_sigma, 2));
  P.diagonal().segment<3>(ei::kVelocity).setConstant(std::pow(o.truth_velocity_sigma, 2));
  P.diagonal().segment<3>(ei::kRotation).setConstant(std::pow(o.truth_attitude_sigma_deg * kDegree, 2));
  setBiasBlocks(o, &P);
  return InitialState(truth, P);
}

InitialState perturbedPrior(const NavState& truth, const InitOptions& o, uint64_t seed) {
  namespace ei = error_index;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::bernoulli_distribution coin(0.5);

  NavState x = truth;
  Matrix15 P = Matrix15::Zero();
  x.v_WI = o.velocity;
  P.diagonal().segment<3>(ei::kVelocity) = o.velocity_sigma.cwiseAbs2();

  const double sigma_theta = o.attitude_3sigma_deg / 3.0 * kDegree;
  Eigen::Vector3d dtheta;
  for (int i = 0; i < 3; ++i) dtheta[i] = sigma_theta * normal(rng);
  // R_true = R̂ Exp(δθ)  ⇒  R̂ = R_true Exp(−δθ).
  x.q_WI = so3::plus(truth.q_WI, -dtheta);
  P.diagonal().segment<3>(ei::kRotation).setConstant(std::max(sigma_theta * sigma_theta, 1e-12));

  for (int i = 0; i < 3; ++i) {
    const double magnitude = o.position_fraction * std::abs(truth.p_WI[i]);
    x.p_WI[i] = truth.p_WI[i] - (coin(rng) ? 1.0 : -1.0) * magnitude;
    P(ei::kPosition + i, ei::kPosition + i) = std::max(magnitude * magnitude, 1.0);
  }
  setBiasBlocks(o, &P);
  return InitialState(x, P);
}

}  // namespace sirvio
