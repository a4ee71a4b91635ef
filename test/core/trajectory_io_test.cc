#include "core/trajectory_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test/core/test_files.h"

namespace sirvio {
namespace {

using test::TempDir;

std::vector<StateEstimate> randomEstimates(int count) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<StateEstimate> out;
  for (int i = 0; i < count; ++i) {
    StateEstimate e;
    e.state.t = 1.0 + 0.1 * i + 1e-7 * n(rng);
    e.state.p_WI = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 1e4;
    e.state.v_WI = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 50;
    e.state.q_WI = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    e.state.b_g = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 1e-4;
    e.state.b_a = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 1e-3;
    e.covariance.setZero();
    for (int k = 0; k < 15; ++k) e.covariance(k, k) = std::exp(n(rng) * 5);
    out.push_back(e);
  }
  return out;
}

void expectSameBits(double a, double b) {
  if (std::isnan(b))
    EXPECT_TRUE(std::isnan(a));
  else
    EXPECT_EQ(a, b);
}

TEST(EstimateCsv, WriteReadRoundTripIsExact) {
  TempDir dir;
  std::vector<StateEstimate> estimates = randomEstimates(20);
  // A diverged filter's estimate must still be recorded.
  estimates[7].state.p_WI.x() = NAN;
  estimates[7].covariance(3, 3) = INFINITY;
  {
    EstimateCsvWriter writer(dir / "est.csv", false);
    for (const auto& e : estimates) writer.write(e);
    writer.close();
  }
  const std::vector<std::string> lines = test::readLines(dir / "est.csv");
  ASSERT_EQ(lines.size(), 21u);
  EXPECT_EQ(lines[0].substr(0, 33), "t,p_x,p_y,p_z,v_x,v_y,v_z,q_w,q_x");
  EXPECT_EQ(lines[0].substr(lines[0].size() - 13), "var_13,var_14");

  const std::vector<StateEstimate> back = readEstimateCsv(dir / "est.csv");
  ASSERT_EQ(back.size(), estimates.size());
  for (size_t i = 0; i < back.size(); ++i) {
    const NavState& a = back[i].state;
    const NavState& b = estimates[i].state;
    EXPECT_EQ(a.t, b.t);
    for (int k = 0; k < 3; ++k) {
      expectSameBits(a.p_WI[k], b.p_WI[k]);
      EXPECT_EQ(a.v_WI[k], b.v_WI[k]);
      EXPECT_EQ(a.b_g[k], b.b_g[k]);
      EXPECT_EQ(a.b_a[k], b.b_a[k]);
    }
    EXPECT_EQ(a.q_WI.coeffs(), b.q_WI.coeffs());
    EXPECT_EQ(back[i].covariance.diagonal(), estimates[i].covariance.diagonal());
    EXPECT_EQ((back[i].covariance - Matrix15(back[i].covariance.diagonal().asDiagonal()))
                  .cwiseAbs()
                  .maxCoeff(),
              0.0);
  }
}

TEST(TumTrajectory, WriteReadRoundTripIsExact) {
  TempDir dir;
  const std::vector<StateEstimate> estimates = randomEstimates(15);
  {
    TumTrajectoryWriter writer(dir / "traj.tum", false);
    for (const auto& e : estimates) writer.write(e.state);
    writer.close();
  }
  const std::vector<std::string> lines = test::readLines(dir / "traj.tum");
  ASSERT_EQ(lines.size(), 16u);
  EXPECT_EQ(lines[0], "# t x y z qx qy qz qw");
  const std::vector<NavState> back = readTumTrajectory(dir / "traj.tum");
  ASSERT_EQ(back.size(), estimates.size());
  for (size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].t, estimates[i].state.t);
    EXPECT_EQ(back[i].p_WI, estimates[i].state.p_WI);
    EXPECT_EQ(back[i].q_WI.coeffs(), estimates[i].state.q_WI.coeffs());
    EXPECT_EQ(back[i].v_WI, Eigen::Vector3d::Zero());
  }
}

TEST(TumTrajectory, ReadsOtherToolsSpacing) {
  TempDir dir;
  test::writeFile(dir / "other.txt",
                  "# timestamp tx ty tz qx qy qz qw\n"
                  "1403636580.838555648  4.688319 -1.786938\t0.783338 -0.153029 -0.827383 -0.082152 0.534108\r\n"
                  "\n"
                  "1403636580.843555328 4.688177 -1.786770 0.787350 -0.152990 -0.826976 -0.082863 0.534640\n");
  const std::vector<NavState> s = readTumTrajectory(dir / "other.txt");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].t, 1403636580.838555648);
  EXPECT_EQ(s[0].p_WI.z(), 0.783338);
  EXPECT_EQ(s[0].q_WI.w(), 0.534108);
  EXPECT_EQ(s[0].q_WI.x(), -0.153029);
}

TEST(TrajectoryFiles, RefuseToOverwriteUnlessAsked) {
  TempDir dir;
  test::writeFile(dir / "est.csv", "precious");
  EXPECT_SIRVIO_ERROR(EstimateCsvWriter(dir / "est.csv", false), "est.csv", "exists");
  EXPECT_SIRVIO_ERROR(TumTrajectoryWriter(dir / "est.csv", false), "est.csv", "exists");
  EXPECT_EQ(test::readFile(dir / "est.csv"), "precious");
  {
    EstimateCsvWriter writer(dir / "est.csv", true);
    writer.write(randomEstimates(1)[0]);
    writer.close();
  }
  EXPECT_EQ(readEstimateCsv(dir / "est.csv").size(), 1u);
  EXPECT_SIRVIO_ERROR(EstimateCsvWriter(dir / "no/such/dir/est.csv", false), "cannot create");
}

TEST(TrajectoryFiles, WritersRefuseTimeNotIncreasing) {
  TempDir dir;
  const std::vector<StateEstimate> e = randomEstimates(2);
  EstimateCsvWriter csv(dir / "est.csv", false);
  csv.write(e[1]);
  EXPECT_SIRVIO_ERROR(csv.write(e[0]), "est.csv", "not after");
  EXPECT_SIRVIO_ERROR(csv.write(e[1]), "not after");
  StateEstimate nan_time = e[1];
  nan_time.state.t = NAN;
  EXPECT_SIRVIO_ERROR(csv.write(nan_time), "not finite");
  TumTrajectoryWriter tum(dir / "t.tum", false);
  tum.write(e[1].state);
  EXPECT_SIRVIO_ERROR(tum.write(e[0].state), "t.tum", "not after");
}

class BadEstimateFile : public ::testing::Test {
 protected:
  void SetUp() override {
    EstimateCsvWriter writer(dir_ / "est.csv", false);
    for (const auto& e : randomEstimates(5)) writer.write(e);
    writer.close();
    TumTrajectoryWriter tum(dir_ / "t.tum", false);
    for (const auto& e : randomEstimates(5)) tum.write(e.state);
    tum.close();
  }
  TempDir dir_;
};

TEST_F(BadEstimateFile, WrongColumnCount) {
  test::replaceLine(dir_ / "est.csv", 3, "1.5,1,2,3");
  EXPECT_SIRVIO_ERROR(readEstimateCsv(dir_ / "est.csv"), "est.csv:3", "expected 32 columns, got 4");
  test::replaceLine(dir_ / "t.tum", 4, "1.5 1 2 3 0 0 0 1 9");
  EXPECT_SIRVIO_ERROR(readTumTrajectory(dir_ / "t.tum"), "t.tum:4", "expected 8 columns, got 9");
}

TEST_F(BadEstimateFile, MalformedNumber) {
  std::vector<std::string> lines = test::readLines(dir_ / "est.csv");
  lines[2].replace(lines[2].find(','), 1, ",x");
  test::writeLines(dir_ / "est.csv", lines);
  EXPECT_SIRVIO_ERROR(readEstimateCsv(dir_ / "est.csv"), "est.csv:3", "expected a number");
}

TEST_F(BadEstimateFile, TimeNotIncreasing) {
  std::vector<std::string> lines = test::readLines(dir_ / "est.csv");
  lines[4] = lines[3];
  test::writeLines(dir_ / "est.csv", lines);
  EXPECT_SIRVIO_ERROR(readEstimateCsv(dir_ / "est.csv"), "est.csv:5", "not after");
  lines = test::readLines(dir_ / "t.tum");
  std::swap(lines[2], lines[3]);
  test::writeLines(dir_ / "t.tum", lines);
  EXPECT_SIRVIO_ERROR(readTumTrajectory(dir_ / "t.tum"), "t.tum:4", "not after");
}

TEST_F(BadEstimateFile, NonFiniteTime) {
  std::vector<std::string> lines = test::readLines(dir_ / "est.csv");
  lines[1] = "nan" + lines[1].substr(lines[1].find(','));
  test::writeLines(dir_ / "est.csv", lines);
  EXPECT_SIRVIO_ERROR(readEstimateCsv(dir_ / "est.csv"), "est.csv:2", "t", "finite");
}

TEST_F(BadEstimateFile, WrongHeader) {
  test::replaceLine(dir_ / "est.csv", 1, "t,x,y,z");
  EXPECT_SIRVIO_ERROR(readEstimateCsv(dir_ / "est.csv"), "est.csv:1", "unexpected header");
}

TEST_F(BadEstimateFile, MissingFile) {
  EXPECT_SIRVIO_ERROR(readEstimateCsv(dir_ / "none.csv"), "none.csv", "not found");
}

}  // namespace
}  // namespace sirvio
