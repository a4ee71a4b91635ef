#include "factors/feature_anchor_change.h"

#include "core/so3.h"

namespace sirvio {

Reanchored reanchorFeature(const InverseDepthFeature& f, const Eigen::Isometry3d& T_WIa,
                           const Eigen::Isometry3d& T_WIb, const Eigen::Isometry3d& T_IC) {
  Reanchored out;
  Matrix36 Jw_a;
  Eigen::Matrix3d Jw_f;
  const Eigen::Vector3d p_W = featureWorldPoint(f, T_WIa, T_IC, &Jw_a, &Jw_f);
  const Eigen::Matrix3d R_CbW = (T_WIb.linear() * T_IC.linear()).transpose();
  const Eigen::Vector3d p_Ib = T_WIb.linear().transpose() * (p_W - T_WIb.translation());
  const Eigen::Vector3d p_Cb = T_IC.inverse() * p_Ib;
  if (!(p_Cb.z() > 0.0)) return out;
  const double iz = 1.0 / p_Cb.z();
  Eigen::Matrix3d Jf_p;
  Jf_p << iz, 0.0, -p_Cb.x() * iz * iz, 0.0, iz, -p_Cb.y() * iz * iz, 0.0, 0.0, -iz * iz;
  out.valid = true;
  out.f = InverseDepthFeature::fromPointInAnchor(p_Cb);
  const Eigen::Matrix3d Jf_W = Jf_p * R_CbW;
  out.J_old_anchor = Jf_W * Jw_a;
  out.J_feature = Jf_W * Jw_f;
  out.J_new_anchor.leftCols<3>() = -Jf_W;
  out.J_new_anchor.rightCols<3>() = Jf_p * T_IC.linear().transpose() * so3::skew(p_Ib);
  return out;
}

}  // namespace sirvio
