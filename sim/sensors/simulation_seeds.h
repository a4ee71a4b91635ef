#pragma once

#include <cstdint>
#include <random>
#include <string_view>

// One seeded generator per noise source (docs/architecture.md, "Conventions"): every
// source's seed is derived from the run seed and the source's name, so adding a source never
// shifts the others' draws and one run seed reproduces every byte.
namespace sirvio::sim {

// SplitMix64 finalizer (Steele, Lea, Flood, "Fast splittable pseudorandom number
// generators", OOPSLA 2014): decorrelates nearby inputs such as seeds 7 and 8.
constexpr uint64_t mixSeed(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// The seed of source `name` (and of its `index`-th instance, e.g. an image's frame number).
constexpr uint64_t deriveSeed(uint64_t run_seed, std::string_view name, uint64_t index = 0) {
  uint64_t h = 0xCBF29CE484222325ull;  // FNV-1a over the name
  for (char c : name) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001B3ull;
  return mixSeed(mixSeed(run_seed ^ h) + index);
}

// A standard normal source with its own generator. The distribution is kept beside its
// generator because std::normal_distribution caches a second draw: sharing one between two
// generators would leak one source's numbers into the other.
class GaussianSource {
 public:
  explicit GaussianSource(uint64_t seed) : rng_(seed) {}
  double operator()() { return normal_(rng_); }
  std::mt19937_64& generator() { return rng_; }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace sirvio::sim
