#include "core/ground_truth.h"

#include <algorithm>
#include <utility>

#include "core/error.h"
#include "core/time.h"

namespace sirvio {

GroundTruth::GroundTruth(std::vector<NavState> states, std::string source)
    : states_(std::move(states)), source_(std::move(source)) {
  ns_.reserve(states_.size());
  for (const NavState& s : states_) {
    const int64_t ns = toNanoseconds(s.t);
    if (!ns_.empty() && ns <= ns_.back())
      throw Error(source_, 0, "ground truth times must increase, at " + std::to_string(s.t) + " s");
    ns_.push_back(ns);
  }
}

double GroundTruth::startTime() const { return states_.empty() ? 0.0 : states_.front().t; }
double GroundTruth::endTime() const { return states_.empty() ? 0.0 : states_.back().t; }

bool GroundTruth::covers(double t) const {
  if (states_.empty()) return false;
  const int64_t ns = toNanoseconds(t);
  return ns >= ns_.front() && ns <= ns_.back();
}

NavState GroundTruth::at(double t) const {
  if (!covers(t))
    throw Error(source_, 0, "no ground truth around " + std::to_string(t) + " s" +
                                (states_.empty() ? " (none at all)"
                                                 : " (it spans " + std::to_string(startTime()) +
                                                       " to " + std::to_string(endTime()) + " s)"));
  const int64_t ns = toNanoseconds(t);
  const size_t j = std::lower_bound(ns_.begin(), ns_.end(), ns) - ns_.begin();
  if (ns_[j] == ns) return states_[j];
  const NavState& a = states_[j - 1];
  const NavState& b = states_[j];
  const double s = static_cast<double>(ns - ns_[j - 1]) / static_cast<double>(ns_[j] - ns_[j - 1]);
  NavState out;
  out.t = t;
  out.p_WI = (1.0 - s) * a.p_WI + s * b.p_WI;
  out.v_WI = (1.0 - s) * a.v_WI + s * b.v_WI;
  out.q_WI = a.q_WI.slerp(s, b.q_WI).normalized();
  out.b_g = (1.0 - s) * a.b_g + s * b.b_g;
  out.b_a = (1.0 - s) * a.b_a + s * b.b_a;
  return out;
}

Eigen::Isometry3d GroundTruth::pose(double t) const {
  const NavState s = at(t);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = s.q_WI.toRotationMatrix();
  T.translation() = s.p_WI;
  return T;
}

}  // namespace sirvio
