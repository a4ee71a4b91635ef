#pragma once

#include <Eigen/Core>
#include <random>

// Random test inputs drawn only from the test's seeded generator: Eigen's Random() draws from
// std::rand, whose state no test seeds, so a failure it causes could not be replayed.
namespace sirvio::test {

// Each entry uniform in [-scale, scale), drawn in index order.
template <int N>
Eigen::Matrix<double, N, 1> uniformVector(std::mt19937_64& rng, double scale = 1.0) {
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = std::uniform_real_distribution<double>(-scale, scale)(rng);
  return v;
}

}  // namespace sirvio::test
