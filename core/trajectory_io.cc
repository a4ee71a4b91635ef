#include "core/trajectory_io.h"

#include <cmath>
#include <filesystem>

#include "core/csv.h"
#include "core/error.h"

namespace sirvio {
namespace {

std::string estimateHeader() {
  std::string h = "t,p_x,p_y,p_z,v_x,v_y,v_z,q_w,q_x,q_y,q_z,b_g_x,b_g_y,b_g_z,b_a_x,b_a_y,b_a_z";
  for (int i = 0; i < error_index::kSize; ++i) h += ",var_" + std::to_string(i);
  return h;
}

constexpr size_t kEstimateColumns = 1 + 3 + 3 + 4 + 3 + 3 + error_index::kSize;

// Strictly increasing finite times, so that every file written reads back.
void checkTime(const std::string& path, double t, bool* has_last, double* last_t) {
  if (!std::isfinite(t)) throw Error(path, 0, "time is not finite");
  if (*has_last && !(t > *last_t))
    throw Error(path, 0,
                "time " + csv::formatDouble(t) + " is not after the previous " +
                    csv::formatDouble(*last_t));
  *has_last = true;
  *last_t = t;
}

void checkReadTime(const csv::Reader& in, double t, bool first, double last_t) {
  if (!first && !(t > last_t))
    in.fail("time " + std::string(in.field(0)) + " is not after the previous " +
            csv::formatDouble(last_t));
}

}  // namespace

EstimateCsvWriter::EstimateCsvWriter(const std::string& path, bool overwrite) : path_(path) {
  csv::openOutput(path, overwrite, out_);
  out_ << estimateHeader() << '\n';
}

void EstimateCsvWriter::write(const StateEstimate& e) {
  const NavState& s = e.state;
  checkTime(path_, s.t, &has_last_, &last_t_);
  const double values[16] = {s.p_WI.x(), s.p_WI.y(), s.p_WI.z(), s.v_WI.x(),
                             s.v_WI.y(), s.v_WI.z(), s.q_WI.w(), s.q_WI.x(),
                             s.q_WI.y(), s.q_WI.z(), s.b_g.x(),  s.b_g.y(),
                             s.b_g.z(),  s.b_a.x(),  s.b_a.y(),  s.b_a.z()};
  out_ << csv::formatDouble(s.t);
  for (double v : values) out_ << ',' << csv::formatDouble(v);
  for (int i = 0; i < error_index::kSize; ++i) out_ << ',' << csv::formatDouble(e.covariance(i, i));
  out_ << '\n';
}

void EstimateCsvWriter::close() { csv::closeOutput(path_, out_); }

TumTrajectoryWriter::TumTrajectoryWriter(const std::string& path, bool overwrite)
    : path_(path) {
  csv::openOutput(path, overwrite, out_);
  out_ << "# t x y z qx qy qz qw\n";
}

void TumTrajectoryWriter::write(const NavState& s) {
  checkTime(path_, s.t, &has_last_, &last_t_);
  const double values[8] = {s.t,        s.p_WI.x(), s.p_WI.y(), s.p_WI.z(),
                            s.q_WI.x(), s.q_WI.y(), s.q_WI.z(), s.q_WI.w()};
  for (int i = 0; i < 8; ++i) out_ << (i ? " " : "") << csv::formatDouble(values[i]);
  out_ << '\n';
}

void TumTrajectoryWriter::close() { csv::closeOutput(path_, out_); }

std::vector<StateEstimate> readEstimateCsv(const std::string& path) {
  csv::Reader in(path);
  std::vector<StateEstimate> estimates;
  bool first_row = true;
  while (in.next()) {
    if (first_row && in.field(0) == "t") {
      std::string header;
      for (size_t i = 0; i < in.columns(); ++i) header += (i ? "," : "") + std::string(in.field(i));
      if (header != estimateHeader()) in.fail("unexpected header; expected " + estimateHeader());
      first_row = false;
      continue;
    }
    first_row = false;
    in.expectColumns(kEstimateColumns);
    StateEstimate e;
    NavState& s = e.state;
    s.t = in.doubleAt(0, "t");
    checkReadTime(in, s.t, estimates.empty(), estimates.empty() ? 0.0 : estimates.back().state.t);
    double v[kEstimateColumns];
    for (size_t i = 1; i < kEstimateColumns; ++i) v[i] = in.anyDoubleAt(i, "value");
    s.p_WI = Eigen::Vector3d(v[1], v[2], v[3]);
    s.v_WI = Eigen::Vector3d(v[4], v[5], v[6]);
    s.q_WI = Eigen::Quaterniond(v[7], v[8], v[9], v[10]);
    s.b_g = Eigen::Vector3d(v[11], v[12], v[13]);
    s.b_a = Eigen::Vector3d(v[14], v[15], v[16]);
    e.covariance.setZero();
    for (int i = 0; i < error_index::kSize; ++i) e.covariance(i, i) = v[17 + i];
    estimates.push_back(e);
  }
  return estimates;
}

std::vector<NavState> readTumTrajectory(const std::string& path) {
  csv::Reader in(path, ' ');
  std::vector<NavState> states;
  while (in.next()) {
    in.expectColumns(8);
    NavState s;
    s.t = in.doubleAt(0, "t");
    checkReadTime(in, s.t, states.empty(), states.empty() ? 0.0 : states.back().t);
    double v[8];
    for (int i = 1; i < 8; ++i) v[i] = in.anyDoubleAt(i, "value");
    s.p_WI = Eigen::Vector3d(v[1], v[2], v[3]);
    s.q_WI = Eigen::Quaterniond(v[7], v[4], v[5], v[6]);
    states.push_back(s);
  }
  return states;
}

}  // namespace sirvio
