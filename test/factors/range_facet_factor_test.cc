#include "factors/range_facet_factor.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <stdexcept>
#include <string>

#include "test/factors/visual_test_scene.h"

namespace sirvio {
namespace {

using test::perturb;
using test::uniform;

enum class Case { kGeneric, kTinyRotation, kGrazing, kFarPoints, kSharedAnchor };
constexpr Case kAllCases[] = {Case::kGeneric, Case::kTinyRotation, Case::kGrazing,
                              Case::kFarPoints, Case::kSharedAnchor};

const char* name(Case c) {
  switch (c) {
    case Case::kGeneric: return "generic";
    case Case::kTinyRotation: return "tiny rotations";
    case Case::kGrazing: return "grazing";
    case Case::kFarPoints: return "far points";
    case Case::kSharedAnchor: return "shared anchor";
  }
  return "";
}

// A facet of a descent: three terrain points on one plane around the point the LRF beam of
// frame k hits, each anchored in an earlier frame (or, for kSharedAnchor, all in frame k).
struct Scene {
  Eigen::Isometry3d T_IC, T_WIk;
  LrfBeam beam;
  std::array<FacetVertex, 3> vertices;
  std::array<Eigen::Vector3d, 3> P_W;  // true terrain points
  Eigen::Vector3d n_W;                 // plane normal
  double range = 0.0;                  // true range along the beam
  double depth_scale = 0.0;            // typical distance, for Jacobian column scales
};

Scene makeScene(std::mt19937_64& rng, Case c) {
  for (int draw = 0; draw < test::kMaxSceneDraws; ++draw) {
    Scene s;
    const double altitude = c == Case::kFarPoints ? uniform(rng, 5e4, 2e5) : uniform(rng, 200, 12000);
    s.depth_scale = altitude;
    s.T_IC = test::randomExtrinsics(rng);
    s.T_WIk = test::randomImuPose(rng, altitude, 0.2);
    s.beam = LrfBeam(
        test::makePose(test::randomRotation(rng, 0.05), test::randomVector(rng, 0.2)));
    if (c == Case::kTinyRotation) {
      s.T_IC.linear() = test::nadirCameraInImu() * so3::Exp(test::randomVector(rng, 1e-9));
      s.T_WIk.linear() = so3::Exp(test::randomVector(rng, 1e-8));
      s.beam = LrfBeam(Eigen::Isometry3d::Identity());
    }
    const Eigen::Isometry3d T_WCk = cameraPose(s.T_WIk, s.T_IC);
    const Eigen::Vector3d o_W = T_WCk * s.beam.origin_C();
    const Eigen::Vector3d d_W = T_WCk.linear() * s.beam.direction_C();
    // Plane through a ground point near z = 0 on the beam; slope up to 40°, or nearly
    // containing the beam (3°–6° between them) for kGrazing.
    Eigen::Vector3d n = test::randomRotation(rng, 0.7) * Eigen::Vector3d::UnitZ();
    if (c == Case::kGrazing) {
      const Eigen::Vector3d side = d_W.cross(test::randomVector(rng, 1.0)).normalized();
      const double angle = uniform(rng, 0.05, 0.1);
      n = (std::cos(angle) * side - std::sin(angle) * d_W).normalized();
    }
    const double t_ground = (o_W.z() + uniform(rng, -0.1, 0.1) * altitude) / -d_W.z();
    const Eigen::Vector3d X = o_W + t_ground * d_W;
    s.n_W = n;
    s.range = t_ground;
    // A triangle of radius 5%–30% of the altitude around X with X inside.
    const Eigen::Vector3d u = n.unitOrthogonal();
    const Eigen::Vector3d v = n.cross(u);
    const double radius = uniform(rng, 0.05, 0.3) * altitude;
    const double phase = uniform(rng, 0, 2 * M_PI);
    for (int i = 0; i < 3; ++i) {
      const double a = phase + i * 2 * M_PI / 3 + uniform(rng, -0.3, 0.3);
      s.P_W[i] = X + radius * uniform(rng, 0.7, 1.3) * (std::cos(a) * u + std::sin(a) * v);
    }
    bool visible = true;
    for (int i = 0; i < 3; ++i) {
      // Anchors up to 5 s earlier on a descent at v_z = −56 m/s (or frame k itself).
      const double dt = uniform(rng, 0.0, 5.0);
      const Eigen::Vector3d vel(uniform(rng, -45, 45), uniform(rng, -45, 45), -56.0);
      s.vertices[i].T_WIa =
          c == Case::kSharedAnchor
              ? s.T_WIk
              : test::makePose(s.T_WIk.linear() * test::randomRotation(rng, 0.05),
                               s.T_WIk.translation() - vel * dt);
      if ((cameraPose(s.vertices[i].T_WIa, s.T_IC).inverse() * s.P_W[i]).z() <= 0.0) {
        visible = false;
        break;
      }
      s.vertices[i].feature = featureFromWorldPoint(s.P_W[i], s.vertices[i].T_WIa, s.T_IC);
    }
    if (visible && s.range > 0.0) return s;
  }
  throw std::runtime_error(std::string("no usable facet scene in kMaxSceneDraws draws: ") +
                           name(c));
}

// The intersection by solving o + t·d = P1 + u·e1 + v·e2 for (t, u, v) directly.
double rayPlaneBySolve(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                       const std::array<Eigen::Vector3d, 3>& P) {
  Eigen::Matrix3d A;
  A << d, -(P[1] - P[0]), -(P[2] - P[0]);
  return A.partialPivLu().solve(P[0] - o)[0];
}

TEST(RangeFacetFactor, ResidualIsZeroAtTheTruthAndMatchesRayPlaneDistance) {
  std::mt19937_64 rng(41);
  for (Case c : kAllCases) {
    for (int trial = 0; trial < 20; ++trial) {
      const Scene s = makeScene(rng, c);
      double r = 1.0;
      FacetHit hit;
      ASSERT_EQ(rangeFacetResidual(s.range, s.T_WIk, s.vertices, s.T_IC, s.beam, &r, nullptr,
                                   &hit),
                FacetStatus::kValid)
          << name(c);
      EXPECT_NEAR(r, 0.0, 1e-9 * s.range) << name(c);
      const Eigen::Isometry3d T_WCk = cameraPose(s.T_WIk, s.T_IC);
      const Eigen::Vector3d o_W = T_WCk * s.beam.origin_C();
      const Eigen::Vector3d d_W = T_WCk.linear() * s.beam.direction_C();
      EXPECT_NEAR(hit.range, rayPlaneBySolve(o_W, d_W, s.P_W), 1e-9 * s.range);
      // The textbook distance (c − nᵀo)/(nᵀd) with the scene's own plane.
      EXPECT_NEAR(hit.range, s.n_W.dot(s.P_W[0] - o_W) / s.n_W.dot(d_W), 1e-9 * s.range);
      EXPECT_LT((hit.point - (o_W + hit.range * d_W)).norm(), 1e-9 * s.range);
      EXPECT_NEAR(hit.barycentric.sum(), 1.0, 1e-9);
      EXPECT_GT(hit.barycentric.minCoeff(), 0.0);  // the scenes put X inside
      EXPECT_LT((hit.barycentric[0] * s.P_W[0] + hit.barycentric[1] * s.P_W[1] +
                 hit.barycentric[2] * s.P_W[2] - hit.point).norm(),
                1e-9 * s.range);
    }
  }
}

// Range along the beam, not depth: a beam tilted by θ from the optical axis over flat ground
// the camera looks straight down at reads depth/cos θ.
TEST(RangeFacetFactor, PredictsRangeAlongTheBeamNotDepth) {
  const double H = 1000.0, theta = 0.3;
  const Eigen::Isometry3d T_IC = test::makePose(test::nadirCameraInImu(), Eigen::Vector3d::Zero());
  const Eigen::Isometry3d T_WIk = test::makePose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, H));
  const LrfBeam beam = LrfBeam(
      test::makePose(so3::Exp(Eigen::Vector3d(theta, 0, 0)), Eigen::Vector3d::Zero()));
  std::array<FacetVertex, 3> v;
  const std::array<Eigen::Vector3d, 3> P = {Eigen::Vector3d(-300, -800, 0),
                                            Eigen::Vector3d(400, -500, 0),
                                            Eigen::Vector3d(0, 200, 0)};
  for (int i = 0; i < 3; ++i) v[i] = {T_WIk, featureFromWorldPoint(P[i], T_WIk, T_IC)};
  double r;
  FacetHit hit;
  ASSERT_EQ(rangeFacetResidual(0.0, T_WIk, v, T_IC, beam, &r, nullptr, &hit), FacetStatus::kValid);
  EXPECT_NEAR(hit.range, H / std::cos(theta), 1e-9);
  EXPECT_NEAR(-r, H / std::cos(theta), 1e-9);
}

// Every Jacobian against central differences at ≥ 20 states per case. Columns are scaled so
// each is checked relatively: pose translations and anchor translations by the scene depth,
// ρ by itself.
TEST(RangeFacetFactor, JacobiansMatchCentralDifferences) {
  std::mt19937_64 rng(42);
  for (Case c : kAllCases) {
    for (int trial = 0; trial < 24; ++trial) {
      const Scene s = makeScene(rng, c);
      const double range_meas = s.range + 3.0;
      double r;
      RangeFacetJacobians J;
      ASSERT_EQ(rangeFacetResidual(range_meas, s.T_WIk, s.vertices, s.T_IC, s.beam, &r, &J),
                FacetStatus::kValid);
      auto residual = [&](const Eigen::Isometry3d& T_WIk, const std::array<FacetVertex, 3>& v) {
        double out = 0.0;
        EXPECT_EQ(rangeFacetResidual(range_meas, T_WIk, v, s.T_IC, s.beam, &out),
                  FacetStatus::kValid);
        return Eigen::VectorXd::Constant(1, out);
      };
      Eigen::VectorXd pose_scales(6);
      pose_scales << s.depth_scale, s.depth_scale, s.depth_scale, 1.0, 1.0, 1.0;
      EXPECT_TRUE(test::scaledJacobianNear(
          J.observer,
          [&](const Eigen::VectorXd& d) { return residual(perturb(s.T_WIk, d), s.vertices); },
          pose_scales))
          << name(c);
      for (int i = 0; i < 3; ++i) {
        EXPECT_TRUE(test::scaledJacobianNear(
            J.anchor[i],
            [&](const Eigen::VectorXd& d) {
              std::array<FacetVertex, 3> v = s.vertices;
              v[i].T_WIa = perturb(v[i].T_WIa, d);
              return residual(s.T_WIk, v);
            },
            pose_scales))
            << name(c) << " vertex " << i;
        EXPECT_TRUE(test::scaledJacobianNear(
            J.feature[i],
            [&](const Eigen::VectorXd& d) {
              std::array<FacetVertex, 3> v = s.vertices;
              v[i].feature = InverseDepthFeature(v[i].feature.vector() + d);
              return residual(s.T_WIk, v);
            },
            Eigen::Vector3d(1.0, 1.0, s.vertices[i].feature.rho)))
            << name(c) << " vertex " << i;
      }
      if (c == Case::kSharedAnchor) {
        // Moving the one shared pose moves beam and facet rigidly: the total is zero.
        const Eigen::Matrix<double, 1, 6> total =
            J.observer + J.anchor[0] + J.anchor[1] + J.anchor[2];
        EXPECT_LT(total.cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, J.observer.cwiseAbs().maxCoeff()));
      }
    }
  }
}

TEST(RangeFacetFactor, FlagsDegenerateGeometry) {
  std::mt19937_64 rng(43);
  const Scene s = makeScene(rng, Case::kGeneric);
  double r = 42.0;
  FacetHit hit;
  // Collinear points.
  {
    std::array<FacetVertex, 3> v = s.vertices;
    const Eigen::Vector3d mid = 0.5 * (s.P_W[0] + s.P_W[1]);
    v[2].feature = featureFromWorldPoint(mid, v[2].T_WIa, s.T_IC);
    EXPECT_EQ(rangeFacetResidual(s.range, s.T_WIk, v, s.T_IC, s.beam, &r, nullptr, &hit),
              FacetStatus::kDegenerateTriangle);
    EXPECT_LT(hit.shape, 1e-6);
    // Two coinciding points.
    v[2].feature = featureFromWorldPoint(s.P_W[1], v[2].T_WIa, s.T_IC);
    EXPECT_EQ(rangeFacetResidual(s.range, s.T_WIk, v, s.T_IC, s.beam, &r), FacetStatus::kDegenerateTriangle);
  }
  // A feature with ρ ≤ 0.
  {
    std::array<FacetVertex, 3> v = s.vertices;
    v[1].feature.rho = 0.0;
    EXPECT_EQ(rangeFacetResidual(s.range, s.T_WIk, v, s.T_IC, s.beam, &r, nullptr, &hit),
              FacetStatus::kFeatureBehindAnchor);
    EXPECT_EQ(hit.status, FacetStatus::kFeatureBehindAnchor);
  }
  // A beam along the plane: grazing, and still grazing just under the threshold.
  const Eigen::Vector3d o(0, 0, 0);
  const std::array<Eigen::Vector3d, 3> P = {Eigen::Vector3d(0, 0, 10), Eigen::Vector3d(1, 0, 10),
                                            Eigen::Vector3d(0, 1, 10)};
  EXPECT_EQ(intersectBeamWithPlane(o, Eigen::Vector3d(1, 0, 0), P).status, FacetStatus::kGrazing);
  const RangeFacetOptions options;
  const double just_under = std::asin(0.9 * options.min_beam_plane_sine);
  const double just_over = std::asin(1.1 * options.min_beam_plane_sine);
  EXPECT_EQ(intersectBeamWithPlane(o, Eigen::Vector3d(std::cos(just_under), 0, std::sin(just_under)), P).status,
            FacetStatus::kGrazing);
  const FacetHit ok =
      intersectBeamWithPlane(o, Eigen::Vector3d(std::cos(just_over), 0, std::sin(just_over)), P);
  EXPECT_EQ(ok.status, FacetStatus::kValid);
  EXPECT_NEAR(ok.range, 10.0 / std::sin(just_over), 1e-9);
  // The plane behind the beam.
  EXPECT_EQ(intersectBeamWithPlane(o, Eigen::Vector3d(0, 0, -1), P).status, FacetStatus::kBehindBeam);
  EXPECT_EQ(r, 42.0);  // no refused call wrote the residual
  for (FacetStatus st : {FacetStatus::kValid, FacetStatus::kFeatureBehindAnchor,
                         FacetStatus::kDegenerateTriangle, FacetStatus::kGrazing,
                         FacetStatus::kBehindBeam}) {
    EXPECT_STRNE(toString(st), "unknown");
  }
}

// Fig. 8a of the paper: zero on planar terrain; on a hill of height Δ under the beam (the
// true range H − Δ) the facet over its flat surroundings is off by −Δ.
TEST(RangeFacetFactor, PlanarityError) {
  const std::array<Eigen::Vector3d, 3> P = {Eigen::Vector3d(-500, -400, 0),
                                            Eigen::Vector3d(600, -300, 0),
                                            Eigen::Vector3d(0, 700, 0)};
  const Eigen::Vector3d o(10, 20, 3000), d(0, 0, -1);
  EXPECT_NEAR(facetPlanarityError(3000.0, o, d, P).value(), 0.0, 1e-9);
  EXPECT_NEAR(facetPlanarityError(3000.0 - 250.0, o, d, P).value(), -250.0, 1e-9);
  // A tilted beam reads the plane at 3000/cos θ; the direction need not be unit.
  const double theta = 0.4;
  const Eigen::Vector3d tilted = 7.0 * Eigen::Vector3d(std::sin(theta), 0, -std::cos(theta));
  EXPECT_NEAR(facetPlanarityError(3000.0 / std::cos(theta), o, tilted, P).value(), 0.0, 1e-9);
  // No number for an invalid facet.
  EXPECT_FALSE(facetPlanarityError(3000.0, o, Eigen::Vector3d(1, 0, 0), P).has_value());
}

TEST(RangeFacetFactor, BlockLayoutSharesPoses) {
  const RangeFacetBlocks distinct = rangeFacetBlocks(PoseId{9}, {PoseId{1}, PoseId{2}, PoseId{3}});
  EXPECT_EQ(distinct.poses.size(), 4u);
  EXPECT_EQ(distinct.poses[0], PoseId{9});
  EXPECT_EQ(distinct.anchor_block, (std::array<int, 3>{1, 2, 3}));
  const RangeFacetBlocks shared = rangeFacetBlocks(PoseId{9}, {PoseId{4}, PoseId{9}, PoseId{4}});
  EXPECT_EQ(shared.poses.size(), 2u);
  EXPECT_EQ(shared.poses[1], PoseId{4});
  EXPECT_EQ(shared.anchor_block, (std::array<int, 3>{1, 0, 1}));
  const RangeFacetBlocks one = rangeFacetBlocks(PoseId{9}, {PoseId{9}, PoseId{9}, PoseId{9}});
  EXPECT_EQ(one.poses.size(), 1u);
  EXPECT_EQ(one.anchor_block, (std::array<int, 3>{0, 0, 0}));
}

// The wrapper for each anchor layout: distinct anchors (4 pose blocks), two features sharing
// one (3), one anchored in the observing frame (3), all in the observing frame (1).
TEST(RangeFacetFactor, CeresWrapperIsWhitenedAndPassesGradientChecker) {
  std::mt19937_64 rng(44);
  const std::array<std::array<uint64_t, 3>, 4> layouts = {{{1, 2, 3}, {1, 1, 2}, {0, 1, 2}, {0, 0, 0}}};
  for (const auto& layout : layouts) {
    for (int trial = 0; trial < 5; ++trial) {
      Scene s = makeScene(rng, Case::kGeneric);
      // Re-anchor features per layout: anchor id 0 is the observing frame.
      std::array<Eigen::Isometry3d, 4> frames = {s.T_WIk, s.vertices[0].T_WIa,
                                                 s.vertices[1].T_WIa, s.vertices[2].T_WIa};
      std::array<PoseId, 3> anchors;
      for (int i = 0; i < 3; ++i) {
        anchors[i] = PoseId{layout[i]};
        s.vertices[i].T_WIa = frames[layout[i]];
        s.vertices[i].feature = featureFromWorldPoint(s.P_W[i], s.vertices[i].T_WIa, s.T_IC);
      }
      const RangeFacetBlocks blocks = rangeFacetBlocks(PoseId{0}, anchors);
      const double sigma = 1.5;
      const RangeFacetCostFunction cost(s.range + 2.0, sigma, s.T_IC, s.beam, blocks);
      ASSERT_EQ(cost.numPoseBlocks(), static_cast<int>(blocks.poses.size()));
      ASSERT_EQ(cost.parameter_block_sizes().size(), blocks.poses.size() + 3);

      std::vector<std::vector<double>> storage;
      for (const PoseId& id : blocks.poses) storage.push_back(test::poseBlock(frames[id.frame]));
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d f = s.vertices[i].feature.vector();
        storage.push_back({f[0], f[1], f[2]});
      }
      std::vector<const double*> params;
      std::vector<bool> is_pose;
      for (size_t b = 0; b < storage.size(); ++b) {
        params.push_back(storage[b].data());
        is_pose.push_back(b < blocks.poses.size());
      }
      double residual;
      ASSERT_TRUE(cost.Evaluate(params.data(), &residual, nullptr));
      EXPECT_NEAR(residual, 2.0 / sigma, 1e-8 * s.range);
      EXPECT_TRUE(test::passesGradientChecker(cost, params, test::poseManifolds(is_pose),
                                              test::visualGradientCheck()))
          << "layout " << layout[0] << layout[1] << layout[2];
    }
  }
  // Invalid geometry makes Evaluate fail rather than return garbage.
  Scene s = makeScene(rng, Case::kGeneric);
  const RangeFacetBlocks blocks = rangeFacetBlocks(PoseId{0}, {PoseId{0}, PoseId{0}, PoseId{0}});
  const RangeFacetCostFunction cost(s.range, 1.0, s.T_IC, s.beam, blocks);
  std::vector<double> pose = test::poseBlock(s.T_WIk);
  std::array<double, 3> f0 = {0.1, 0.1, 1e-3}, f1 = {0.1, 0.1, 1e-3}, f2 = {0.2, 0.2, -1e-3};
  const double* params[] = {pose.data(), f0.data(), f1.data(), f2.data()};
  double residual;
  EXPECT_FALSE(cost.Evaluate(params, &residual, nullptr));
}

}  // namespace
}  // namespace sirvio
