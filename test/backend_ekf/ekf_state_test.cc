#include "backend_ekf/ekf_state.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include "backend_ekf/slam_update.h"
#include "test/backend_ekf/ekf_test_state.h"
#include "test/support/jacobian_check.h"

namespace sirvio::test {
namespace {

const Eigen::Isometry3d kTIC = [] {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = so3::Exp(Eigen::Vector3d(0.01, -0.02, 0.03));
  T.translation() = Eigen::Vector3d(0.1, -0.05, 0.02);
  return T;
}();

double asymmetry(const Eigen::MatrixXd& P) { return (P - P.transpose()).cwiseAbs().maxCoeff(); }

TEST(EkfStateTest, PlusMinusRoundTrip) {
  const EkfState s = testState(4, 1, kTIC);
  Eigen::VectorXd d(s.dim());
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n01;
  for (int i = 0; i < d.size(); ++i) d[i] = 1e-3 * n01(rng);
  EkfState t = s;
  t.plus(d);
  EXPECT_LT((s.minus(t) - d).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(EkfStateTest, CloneAndFeatureAugmentationMatchTheDenseFormula) {
  EkfState s = testState(2, 2, kTIC);
  const Eigen::MatrixXd P0 = s.covariance();
  const int n = s.dim();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, n);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  for (int i = 0; i < J.size(); ++i) J.data()[i] = n01(rng);
  const Eigen::Matrix3d Q = Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal();
  FeatureBlock f;
  f.track_id = 7;
  f.anchor_ns = 0;
  f.f = InverseDepthFeature(0.1, 0.2, 0.001);
  s.addFeature(f, J, Q);
  Eigen::MatrixXd expected(n + 3, n + 3);
  expected << P0, P0 * J.transpose(), J * P0, J * P0 * J.transpose() + Q;
  EXPECT_LT((s.covariance() - expected).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(s.feature(7)->index, n);

  // Removing a block in the middle deletes its rows and columns and shifts the later blocks.
  const int first = s.feature(100)->index;
  const Eigen::MatrixXd P1 = s.covariance();
  s.removeFeature(100);
  Eigen::MatrixXd kept(n, n);
  std::vector<int> idx;
  for (int i = 0; i < n + 3; ++i)
    if (i < first || i >= first + 3) idx.push_back(i);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) kept(i, j) = P1(idx[i], idx[j]);
  EXPECT_EQ((s.covariance() - kept).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(s.feature(7)->index, n - 3);
}

TEST(EkfStateTest, LazyPropagationEqualsStepByStep) {
  EkfState a = testState(2, 4, kTIC), b = a;
  std::mt19937_64 rng(6);
  std::normal_distribution<double> n01;
  Eigen::MatrixXd P = a.covariance();
  for (int k = 0; k < 3; ++k) {
    Matrix15 Phi = Matrix15::Identity();
    for (int i = 0; i < 225; ++i) Phi.data()[i] += 0.05 * n01(rng);
    const Matrix15 Q = Matrix15::Identity() * 1e-4;
    a.propagate(a.imu(), Phi, Q);
    Eigen::MatrixXd T = Eigen::MatrixXd::Identity(P.rows(), P.cols());
    T.topLeftCorner<15, 15>() = Phi;
    P = T * P * T.transpose();
    P.topLeftCorner<15, 15>() += Q;
  }
  EXPECT_LT((a.covariance() - P).cwiseAbs().maxCoeff(), 1e-12);
}

// A linear measurement of random rows, for the update's algebra.
EkfState::Model linearModel(const Eigen::MatrixXd& H, const Eigen::VectorXd& r) {
  return [H, r](const EkfState&, Eigen::MatrixXd* Ho, Eigen::VectorXd* ro) {
    *Ho = H;
    *ro = r;
    return true;
  };
}

TEST(EkfStateTest, UpdateMatchesTheKalmanFormulaAndStaysSymmetric) {
  for (int rows : {4, 60}) {  // 60 > dim(): QR compression on
    EkfState s = testState(3, 7, kTIC);
    const int n = s.dim();
    ASSERT_EQ(rows > n, rows == 60);
    std::mt19937_64 rng(8 + rows);
    std::normal_distribution<double> n01;
    Eigen::MatrixXd H(rows, n);
    Eigen::VectorXd r(rows);
    for (int i = 0; i < H.size(); ++i) H.data()[i] = n01(rng);
    for (int i = 0; i < rows; ++i) r[i] = n01(rng);
    const Eigen::MatrixXd P = s.covariance();
    Eigen::MatrixXd S = H * P * H.transpose() + Eigen::MatrixXd::Identity(rows, rows);
    const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
    const Eigen::MatrixXd P_expected = P - K * H * P;
    const Eigen::VectorXd d_expected = K * r;
    const EkfState before = s;
    ASSERT_TRUE(s.update(linearModel(H, r), 1));
    EXPECT_LT((s.covariance() - P_expected).cwiseAbs().maxCoeff(), 1e-9 * P.cwiseAbs().maxCoeff());
    EXPECT_EQ(asymmetry(s.covariance()), 0.0);
    EXPECT_LT((before.minus(s) - d_expected).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_TRUE(s.healthProblem().empty()) << s.healthProblem();
  }
}

TEST(EkfStateTest, ReprojectionRowsAreTheNumericJacobianThroughBoxplus) {
  const EkfState s = testState(4, 9, kTIC);
  const double sigma = 0.002;
  for (uint64_t id : {100u, 101u}) {
    for (int64_t observer : {int64_t{0}, int64_t{200000000}}) {
      const FeatureBlock& f = *s.feature(id);
      const CloneBlock& c = *s.clone(observer);
      // The feature's true projection in the observer, slightly perturbed.
      const Eigen::Vector3d p_C =
          cameraPose(c.T_WI, kTIC).inverse() * featureWorldPoint(f.f, s.clone(f.anchor_ns)->T_WI, kTIC);
      const Eigen::Vector2d z = p_C.head<2>() / p_C.z() + Eigen::Vector2d(1e-3, -2e-3);
      Eigen::Vector2d r;
      Eigen::Matrix<double, 2, Eigen::Dynamic> H;
      ASSERT_TRUE(reprojectionRows(s, id, z, observer, kTIC, sigma, &r, &H));
      auto fn = [&](const Eigen::VectorXd& d) {
        EkfState t = s;
        t.plus(d);
        Eigen::Vector2d rr;
        Eigen::Matrix<double, 2, Eigen::Dynamic> HH;
        reprojectionRows(t, id, z, observer, kTIC, sigma, &rr, &HH);
        return Eigen::VectorXd(rr);
      };
      // r = (z − h)/σ, H = ∂h/∂x / σ: the residual's Jacobian is −H.
      expectJacobianNear(Eigen::MatrixXd(-H), fn, s.dim(), 1e-6, 1e-6);
    }
  }
}

TEST(EkfStateTest, HealthFlagsNonFiniteAndIndefiniteCovariances) {
  EkfState s = testState(2, 10, kTIC);
  EXPECT_TRUE(s.healthProblem().empty());
  // A rank-one "update" with a huge negative gain breaks semi-definiteness.
  Matrix15 Q = Matrix15::Zero();
  Q(3, 3) = -10.0;
  s.propagate(s.imu(), Matrix15::Identity(), Q);
  EXPECT_FALSE(s.healthProblem().empty());
}

}  // namespace
}  // namespace sirvio::test
