#include "backend_ekf/clone_window.h"

#include <cmath>
#include <vector>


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
      // Indices are read after any removal above: removing a block shifts those after it.
      J.middleCols<6>(state->clone(oldest.t_ns)->index) = r.J_old_anchor;
      J.middleCols<3>(fb.index) = r.J_feature;
      J.middleCols<6>(state->clone(newest.t_ns)->index) = r.J_new_anchor;
      state->transformFeature(id, r.f, newest.t_ns, J);
      ++reanchored;
    }
    state->removeClone(oldest.t_ns);
  }
  return reanchored;
}

const CloneBlock* cloneImagesBack(const EkfState& state, int64_t t_ns, int images_back,
                                  double rate_hz) {
  const double period_ns = 1e9 / rate_hz;
  const double target_ns = static_cast<double>(t_ns) - images_back * period_ns;
  const CloneBlock* best = nullptr;
  double best_gap = 0.5 * period_ns;
  for (const auto& [stamp, c] : state.clones()) {
    const double gap = std::abs(static_cast<double>(stamp) - target_ns);
    if (gap < best_gap) best_gap = gap, best = &c;
  }
  return best;
}

}  // namespace sirvio
