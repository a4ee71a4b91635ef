#pragma once

#include <fstream>
#include <string>
#include <vector>

#include "core/types.h"

// Estimate files (docs/architecture.md, "Dataset layout"): a CSV with time, p, v, q, biases
// and the covariance diagonal, and a TUM trajectory "t x y z qx qy qz qw" that common
// evaluation tools read.
namespace sirvio {

// Streams estimates to CSV. The header names every column:
// t,p_x,p_y,p_z,v_x,v_y,v_z,q_w,q_x,q_y,q_z,b_g_x,..,b_a_z,var_0,..,var_14
// t is in seconds; var_i is the covariance diagonal in error-state order [δp δv δθ δb_g δb_a].
// Times must increase strictly. State values may be nan or inf (a diverged filter), so that
// the file still records the run; every number has 17 significant digits.
class EstimateCsvWriter {
 public:
  // Refuses an existing file unless overwrite is true.
  EstimateCsvWriter(const std::string& path, bool overwrite);
  void write(const StateEstimate& estimate);
  void close();

 private:
  std::string path_;
  std::ofstream out_;
  bool has_last_ = false;
  double last_t_ = 0.0;
};

// Streams a TUM trajectory of the IMU pose: "t x y z qx qy qz qw", t in seconds,
// space-separated, after one '#' comment line.
class TumTrajectoryWriter {
 public:
  TumTrajectoryWriter(const std::string& path, bool overwrite);
  void write(const NavState& state);
  void close();

 private:
  std::string path_;
  std::ofstream out_;
  bool has_last_ = false;
  double last_t_ = 0.0;
};

// Reads a file written by EstimateCsvWriter back (for eval tools and tests); the covariance
// off the diagonal is zero. Error naming file and line for a malformed row or a time that
// does not increase.
std::vector<StateEstimate> readEstimateCsv(const std::string& path);

// Reads a TUM trajectory (any tool's); velocity and biases are zero.
std::vector<NavState> readTumTrajectory(const std::string& path);

}  // namespace sirvio
