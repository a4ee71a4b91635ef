#pragma once

#include <fstream>
#include <string>
#include <vector>

#include "core/types.h"

// Estimate files (ARCHITECTURE.md): a CSV with time, p, v, q, biases and the covariance
// diagonal, and a TUM trajectory "t x y z qx qy qz qw" that common evaluation tools read.
namespace sirvio {

// Streams estimates to CSV. The header names every column:
// t,p_x,p_y,p_z,v_x,v_y,v_z,q_w,q_x,q_y,q_z,b_g_x,..,b_a_z,var_0,..,var_14
class EstimateCsvWriter {
 public:
  // Refuses an existing file unless overwrite is true.
  EstimateCsvWriter(const std::string& path, bool overwrite);
  void write(const StateEstimate& estimate);
  void close();

 private:
  std::string path_;
  std::ofstream out_;
};

// Streams a TUM trajectory of the IMU pose.
class TumTrajectoryWriter {
 public:
  TumTrajectoryWriter(const std::string& path, bool overwrite);
  void write(const NavState& state);
  void close();

 private:
  std::string path_;
  std::ofstream out_;
};

// Reads a file written by EstimateCsvWriter back (for eval tools and tests).
std::vector<StateEstimate> readEstimateCsv(const std::string& path);

}  // namespace sirvio
