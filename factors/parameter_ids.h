#pragma once

#include <cstdint>
#include <functional>

// Typed ids for Ceres parameter blocks (as in OKVIS2): the smoother keys its blocks by what
// they are, never by pointer address, so that a map lookup cannot confuse a pose with a
// feature and the order of blocks does not depend on the allocator.
namespace sirvio {

// Pose [p_WI, q_WI] of keyframe `frame` (7 doubles, PoseManifold).
struct PoseId {
  uint64_t frame = 0;
};
// [v_WI, b_g, b_a] of keyframe `frame` (9 doubles, Euclidean).
struct SpeedBiasId {
  uint64_t frame = 0;
};
// Anchored inverse-depth feature (α, β, ρ) of track `track` (3 doubles, Euclidean).
struct FeatureId {
  uint64_t track = 0;
};
// Camera-IMU extrinsics T_IC of camera `camera` (7 doubles, PoseManifold; fixed by default).
struct ExtrinsicsId {
  uint32_t camera = 0;
};

#define SIRVIO_DEFINE_ID_OPERATORS(Id, member)                                         \
  inline bool operator==(const Id& a, const Id& b) { return a.member == b.member; } \
  inline bool operator!=(const Id& a, const Id& b) { return a.member != b.member; } \
  inline bool operator<(const Id& a, const Id& b) { return a.member < b.member; }

SIRVIO_DEFINE_ID_OPERATORS(PoseId, frame)
SIRVIO_DEFINE_ID_OPERATORS(SpeedBiasId, frame)
SIRVIO_DEFINE_ID_OPERATORS(FeatureId, track)
SIRVIO_DEFINE_ID_OPERATORS(ExtrinsicsId, camera)

#undef SIRVIO_DEFINE_ID_OPERATORS

}  // namespace sirvio

// Hashes, so the ids key std::unordered_map directly.
template <>
struct std::hash<sirvio::PoseId> {
  size_t operator()(const sirvio::PoseId& id) const noexcept {
    return std::hash<uint64_t>{}(id.frame);
  }
};
template <>
struct std::hash<sirvio::SpeedBiasId> {
  size_t operator()(const sirvio::SpeedBiasId& id) const noexcept {
    return std::hash<uint64_t>{}(id.frame);
  }
};
template <>
struct std::hash<sirvio::FeatureId> {
  size_t operator()(const sirvio::FeatureId& id) const noexcept {
    return std::hash<uint64_t>{}(id.track);
  }
};
template <>
struct std::hash<sirvio::ExtrinsicsId> {
  size_t operator()(const sirvio::ExtrinsicsId& id) const noexcept {
    return std::hash<uint32_t>{}(id.camera);
  }
};
