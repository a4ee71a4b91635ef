#include "backend_sliding/window_state.h"

#include <cassert>

#include "factors/imu_factor.h"

namespace sirvio {

NavState WindowFrame::navState() const {
  NavState s = navStateFromBlocks(pose, speed_bias);
  s.t = t;
  return s;
}

void WindowFrame::setNavState(const NavState& s) { navStateToBlocks(s, pose, speed_bias); }

int blockTangentIndex(int i) {
  using namespace error_index;
  if (i < kVelocity) return i;                       // δp → 0..2
  if (i < kRotation) return 6 + (i - kVelocity);     // δv → 6..8
  if (i < kGyroBias) return 3 + (i - kRotation);     // δθ → 3..5
  return i;                                          // δb_g, δb_a → 9..14
}

Matrix15 errorToBlockOrder(const Matrix15& M) {
  Matrix15 out;
  for (int i = 0; i < 15; ++i)
    for (int j = 0; j < 15; ++j) out(blockTangentIndex(i), blockTangentIndex(j)) = M(i, j);
  return out;
}

Matrix15 blockToErrorOrder(const Matrix15& M) {
  Matrix15 out;
  for (int i = 0; i < 15; ++i)
    for (int j = 0; j < 15; ++j) out(i, j) = M(blockTangentIndex(i), blockTangentIndex(j));
  return out;
}

double* WindowState::block(const BlockRef& b) {
  switch (b.kind) {
    case BlockRef::Kind::kPose: return frames.at(b.id).pose;
    case BlockRef::Kind::kSpeedBias: return frames.at(b.id).speed_bias;
    case BlockRef::Kind::kFeature: return features.at(b.id).block;
  }
  return nullptr;
}

bool WindowState::contains(const BlockRef& b) const {
  return b.kind == BlockRef::Kind::kFeature ? features.count(b.id) > 0 : frames.count(b.id) > 0;
}

Eigen::VectorXd WindowState::linearizationValue(const BlockRef& b, bool fej) {
  if (fej)
    if (std::optional<Eigen::VectorXd> x_lin = firstEstimate(b)) return *x_lin;
  return Eigen::Map<const Eigen::VectorXd>(block(b), b.priorBlock().ambient_size);
}

std::optional<Eigen::VectorXd> WindowState::firstEstimate(const BlockRef& b) const {
  if (b.kind == BlockRef::Kind::kFeature) {
    const WindowFeature& f = features.at(b.id);
    if (f.block_lin) return Eigen::VectorXd(*f.block_lin);
    return std::nullopt;
  }
  const WindowFrame& f = frames.at(b.id);
  if (b.kind == BlockRef::Kind::kPose && f.pose_lin) return Eigen::VectorXd(*f.pose_lin);
  if (b.kind == BlockRef::Kind::kSpeedBias && f.speed_bias_lin)
    return Eigen::VectorXd(*f.speed_bias_lin);
  return std::nullopt;
}

void WindowState::setLinearizationPoint(const BlockRef& b, const Eigen::VectorXd& x_lin) {
  if (b.kind == BlockRef::Kind::kPose) {
    auto& f = frames.at(b.id);
    if (!f.pose_lin) f.pose_lin = Vector7(x_lin);
  } else if (b.kind == BlockRef::Kind::kSpeedBias) {
    auto& f = frames.at(b.id);
    if (!f.speed_bias_lin) f.speed_bias_lin = Vector9(x_lin);
  } else {
    auto& f = features.at(b.id);
    if (!f.block_lin) f.block_lin = Eigen::Vector3d(x_lin);
  }
}

int WindowState::numKeyframes() const {
  int n = 0;
  for (const auto& [id, f] : frames) n += f.keyframe ? 1 : 0;
  return n;
}

int WindowState::numRangeFeatures() const {
  int n = 0;
  for (const auto& [track, f] : features) n += f.is_range_feature ? 1 : 0;
  return n;
}

}  // namespace sirvio
