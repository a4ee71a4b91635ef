#include "sim/render/shading_kernel.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace sirvio::sim {
namespace {

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

struct Reference {
  double x, y, distance, footprint, lambert;
};

// The renderer's per-pixel shading geometry in Eigen, as it was before the kernel.
Reference eigenShading(const Eigen::Matrix3d& R_WC, const Eigen::Vector3d& p_WC,
                       const Eigen::Vector3d& sun_W, double inv_fx, double bx, double by,
                       double iz, float nx, float ny, float nz) {
  const Eigen::Vector3d b_C(bx, by, 1.0);
  const double b2 = Eigen::Vector3d(bx, by, 1.0).squaredNorm(), norm = std::sqrt(b2);
  const double distance = norm / iz;
  const Eigen::Vector3d d_W = R_WC * b_C / norm;
  const Eigen::Vector3d point = p_WC + distance * d_W;
  const Eigen::Vector3d n = Eigen::Vector3d(nx, ny, nz).normalized();
  return {point.x(), point.y(), distance,
          distance * inv_fx / b2 / std::max(std::fabs(n.dot(d_W)), 0.2),
          std::max(0.0, n.dot(sun_W)) * (1.0 / sun_W.z())};
}

// The vectorized clone this machine runs gives the Eigen expressions' bits on every drawn
// pixel, for row lengths with and without a vector tail, grazing and back-facing normals
// and a zero normal; an FMA or a reordered sum would change low bits and fail here.
TEST(ShadingKernel, MatchesTheEigenExpressionsBitForBit) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int compared = 0;
  for (int n : {1, 7, 37, 640}) {
    const Eigen::Matrix3d R_WC =
        Eigen::Quaterniond(Eigen::Vector4d(unit(rng), unit(rng), unit(rng), unit(rng))
                               .normalized())
            .toRotationMatrix();
    const Eigen::Vector3d p_WC(4e4 * unit(rng), 4e4 * unit(rng), 12000.0 + 100.0 * unit(rng));
    const Eigen::Vector3d sun_W = Eigen::Vector3d(unit(rng), unit(rng), 1.5).normalized();
    shading_kernel::View view;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) view.R_WC[3 * r + c] = R_WC(r, c);
      view.p_WC[r] = p_WC[r];
      view.sun_W[r] = sun_W[r];
    }
    view.inv_fx = 1.0 / 411.7;
    view.inv_sun_z = 1.0 / sun_W.z();
    std::vector<double> bx(n), by(n), b2(n), norm(n), iz(n);
    std::vector<float> nx(n), ny(n), nz(n);
    for (int i = 0; i < n; ++i) {
      bx[i] = 0.8 * unit(rng);
      by[i] = 0.6 * unit(rng);
      b2[i] = Eigen::Vector3d(bx[i], by[i], 1.0).squaredNorm();
      norm[i] = std::sqrt(b2[i]);
      iz[i] = i % 5 == 4 ? 0.0 : 1.0 / (200.0 + 12000.0 * (0.5 + 0.5 * unit(rng)));
      nx[i] = static_cast<float>(unit(rng));
      ny[i] = static_cast<float>(unit(rng));
      nz[i] = static_cast<float>(i % 9 == 3 ? -0.2 : 1.0 + unit(rng));
    }
    nx[0] = ny[0] = nz[0] = 0.0f;  // Eigen leaves a zero vector as it is
    std::vector<double> x(n), y(n), distance(n), footprint(n), lambert(n);
    shading_kernel::shadeRow(view, bx.data(), by.data(), b2.data(), norm.data(), iz.data(),
                             nx.data(), ny.data(), nz.data(), x.data(), y.data(),
                             distance.data(), footprint.data(), lambert.data(), n);
    for (int i = 0; i < n; ++i) {
      if (!(iz[i] > 0.0)) continue;
      const Reference ref = eigenShading(R_WC, p_WC, sun_W, view.inv_fx, bx[i], by[i], iz[i],
                                         nx[i], ny[i], nz[i]);
      ASSERT_TRUE(sameBits(x[i], ref.x)) << "n " << n << " pixel " << i;
      ASSERT_TRUE(sameBits(y[i], ref.y)) << "n " << n << " pixel " << i;
      ASSERT_TRUE(sameBits(distance[i], ref.distance)) << "n " << n << " pixel " << i;
      ASSERT_TRUE(sameBits(footprint[i], ref.footprint)) << "n " << n << " pixel " << i;
      ASSERT_TRUE(sameBits(lambert[i], ref.lambert)) << "n " << n << " pixel " << i;
      ++compared;
    }
  }
  EXPECT_GT(compared, 500);
}

}  // namespace
}  // namespace sirvio::sim
