#include "core/imu_intervals.h"

#include <gtest/gtest.h>

#include <deque>
#include <utility>
#include <vector>

#include "core/types.h"

namespace sirvio {
namespace {

// (index of the sample, covered length) for every call.
template <class Samples>
std::vector<std::pair<int, double>> intervals(const Samples& samples, double t0, double t1) {
  std::vector<std::pair<int, double>> out;
  forEachImuInterval(samples, t0, t1, [&](const ImuSample& s, double dt) {
    out.emplace_back(static_cast<int>(&s - &samples[0]), dt);
  });
  return out;
}

std::vector<ImuSample> samplesAt(const std::vector<double>& times) {
  std::vector<ImuSample> samples;
  for (double t : times) {
    ImuSample s;
    s.t = t;
    samples.push_back(s);
  }
  return samples;
}

void expectIntervals(const std::vector<std::pair<int, double>>& got,
                     const std::vector<std::pair<int, double>>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].first, want[k].first) << "call " << k;
    EXPECT_NEAR(got[k].second, want[k].second, 1e-15) << "call " << k;  // one subtraction
  }
}

TEST(ImuIntervals, ClipsTheWindowToItsEnds) {
  const auto s = samplesAt({0.0, 0.1, 0.2, 0.3});
  expectIntervals(intervals(s, 0.05, 0.25), {{0, 0.05}, {1, 0.1}, {2, 0.05}});
  // Whole-sample windows.
  expectIntervals(intervals(s, 0.1, 0.3), {{1, 0.1}, {2, 0.1}});
}

TEST(ImuIntervals, TheLastSampleHoldsToTheEndAndNothingPrecedesTheFirst) {
  const auto s = samplesAt({0.0, 0.1, 0.2, 0.3});
  expectIntervals(intervals(s, 0.25, 0.5), {{2, 0.05}, {3, 0.2}});
  expectIntervals(intervals(s, -0.1, 0.15), {{0, 0.1}, {1, 0.05}});
  EXPECT_TRUE(intervals(samplesAt({}), 0.0, 1.0).empty());
  EXPECT_TRUE(intervals(s, 0.5, 0.5).empty());
}

TEST(ImuIntervals, RepeatedStampsCoverNothingAndDequesWorkAlike) {
  const auto v = samplesAt({0.0, 0.1, 0.1, 0.2});
  expectIntervals(intervals(v, 0.0, 0.2), {{0, 0.1}, {2, 0.1}});
  const std::deque<ImuSample> d(v.begin(), v.end());
  std::vector<double> lengths;
  forEachImuInterval(d, 0.0, 0.2, [&](const ImuSample&, double dt) { lengths.push_back(dt); });
  EXPECT_EQ(lengths, (std::vector<double>{0.1, 0.1}));
}

}  // namespace
}  // namespace sirvio
