#include "backend_ekf/clone_window.h"

#include <vector>

#include "core/so3.h"

namespace sirvio {

int trimWindow(EkfState* state, int n_poses_max, const Eigen::Isometry3d& T_IC) {
  int reanchored = 0;
  while (static_cast<int>(state->clones().size()) > n_poses_max) {
    const CloneBlock oldest = state->clones().begin()->second;
    const CloneBlock newest = state->clones().rbegin()->second;
    std::vector<uint64_t> ids;
    for (const auto& [id, f] : state->features())
      if (f.anchor_ns == oldest.t_ns) ids.push_back(id);
    for (uint64_t id : ids) {
      const FeatureBlock& fb = *state->feature(id);
      const Reanchored r = reanchorFeature(fb.f, oldest.T_WI, newest.T_WI, T_IC);
      if (!r.valid) {
        state->removeFeature(id);
        continue;
      }
      Eigen::MatrixXd J = Eigen::MatrixXd::Zero(kFeatureSize, state->dim());
      J.middleCols<6>(oldest.index) = r.J_old_anchor;
      J.middleCols<3>(fb.index) = r.J_feature;
      J.middleCols<6>(newest.index) = r.J_new_anchor;
      state->transformFeature(id, r.f, newest.t_ns, J);
      ++reanchored;
    }
    state->removeClone(oldest.t_ns);
  }
  return reanchored;
}

}  // namespace sirvio
