#include "frontend/range_feature_selector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace sirvio {
namespace {

SelectorOptions makeOptions(double threshold, int lookahead) {
  SelectorOptions o;
  o.threshold = threshold;
  o.lookahead = lookahead;
  return o;
}

// Runs a series through the selector; every frame has an LRF reading unless listed.
std::vector<size_t> run(const std::vector<double>& scores, double threshold, int lookahead,
                        const std::vector<bool>& has_range = {}) {
  RangeFeatureSelector selector(makeOptions(threshold, lookahead));
  std::vector<size_t> fired;
  for (size_t i = 0; i < scores.size(); ++i) {
    const bool r = has_range.empty() ? true : has_range[i];
    if (auto f = selector.push(scores[i], r)) {
      // Condition (2) is known exactly lookahead frames later.
      EXPECT_EQ(*f + lookahead, i);
      fired.push_back(*f);
    }
  }
  EXPECT_EQ(fired, selector.triggers());
  return fired;
}

// The paper's two conditions written out directly, as the oracle.
std::vector<size_t> oracle(const std::vector<double>& s, double threshold, int n,
                           const std::vector<bool>& has_range) {
  std::vector<size_t> out;
  for (size_t t = 0; t + n < s.size(); ++t) {
    if (!has_range[t] || std::isnan(s[t]) || !(s[t] > threshold)) continue;
    bool peak = true;
    for (int i = 1; i <= n; ++i)
      if (!std::isnan(s[t + i]) && !(s[t] > s[t + i])) peak = false;
    if (peak) out.push_back(t);
  }
  return out;
}

TEST(RangeFeatureSelector, SinglePeakTriggersAtThePeak) {
  EXPECT_EQ(run({1, 2, 5, 9, 4, 3, 2, 1}, 4.0, 3), std::vector<size_t>({3}));
  // With a lower threshold the falling side also meets both conditions at frame 4.
  EXPECT_EQ(run({1, 2, 5, 9, 4, 3, 2, 1}, 3.0, 3), std::vector<size_t>({3, 4}));
}

TEST(RangeFeatureSelector, RisingSeriesNeverTriggersUntilItFalls) {
  EXPECT_TRUE(run({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 0.0, 2).empty());
  EXPECT_EQ(run({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 0, 0}, 0.0, 2), std::vector<size_t>({9}));
}

TEST(RangeFeatureSelector, ValueEqualToThresholdDoesNotTrigger) {
  EXPECT_TRUE(run({0, 5, 1, 1, 1}, 5.0, 2).empty());
  EXPECT_EQ(run({0, 5.000001, 1, 1, 1}, 5.0, 2), std::vector<size_t>({1}));
  EXPECT_TRUE(run({0, 4.999999, 1, 1, 1}, 5.0, 2).empty());
}

TEST(RangeFeatureSelector, TieInsideLookaheadDoesNotTrigger) {
  // 8 at frame 1 is matched at frame 3, so frame 1 is no strict peak; frame 3 is.
  EXPECT_EQ(run({0, 8, 2, 8, 1, 1, 1}, 1.0, 3), std::vector<size_t>({3}));
}

TEST(RangeFeatureSelector, PlateauTriggersOnlyAtItsLastFrame) {
  EXPECT_EQ(run({0, 7, 7, 7, 3, 2, 1, 0}, 2.5, 2), std::vector<size_t>({3, 4}));
  // A plateau longer than the lookahead: still only its last frame.
  EXPECT_EQ(run({7, 7, 7, 7, 7, 0, 0}, 1.0, 2), std::vector<size_t>({4}));
  // A constant series never has a strict peak.
  EXPECT_TRUE(run(std::vector<double>(20, 9.0), 1.0, 3).empty());
}

TEST(RangeFeatureSelector, PeakWithinLookaheadOfTheEndNeverTriggers) {
  EXPECT_TRUE(run({0, 1, 2, 9, 1}, 1.0, 2).empty());
  EXPECT_EQ(run({0, 1, 2, 9, 1, 0}, 1.0, 2), std::vector<size_t>({3}));
  EXPECT_TRUE(run({9}, 1.0, 1).empty());
  EXPECT_TRUE(run({}, 1.0, 1).empty());
}

TEST(RangeFeatureSelector, LaterHigherScoreWithinLookaheadBlocks) {
  // Frame 1 (6) is beaten at frame 4 (7), which is 3 frames later: blocked for N = 3,
  // allowed for N = 2.
  EXPECT_EQ(run({0, 6, 1, 1, 7, 0, 0, 0}, 1.0, 3), std::vector<size_t>({4}));
  EXPECT_EQ(run({0, 6, 1, 1, 7, 0, 0, 0}, 1.0, 2), std::vector<size_t>({1, 4}));
}

TEST(RangeFeatureSelector, DecreasingSeriesTriggersEveryFrameAboveThreshold) {
  // Condition (2) holds everywhere on a strictly falling series; (1) stops it at 5.
  EXPECT_EQ(run({9, 8, 7, 6, 5, 4, 3, 2}, 5.0, 1), std::vector<size_t>({0, 1, 2, 3}));
}

TEST(RangeFeatureSelector, FrameWithoutRangeNeverTriggersButStillBlocks) {
  const std::vector<double> s = {0, 9, 1, 1, 1, 1};
  EXPECT_TRUE(run(s, 1.0, 2, {true, false, true, true, true, true}).empty());
  // The unranged frame's high score still counts in the lookahead of frame 1.
  EXPECT_TRUE(run({0, 5, 9, 1, 1, 1}, 1.0, 2, {true, true, false, true, true, true}).empty());
}

TEST(RangeFeatureSelector, NanScoreNeverTriggersAndDoesNotBlock) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(run({0, 5, nan, 1, 1}, 1.0, 2), std::vector<size_t>({1}));
  EXPECT_TRUE(run({nan, nan, nan, nan}, 1.0, 1).empty());
}

TEST(RangeFeatureSelector, DisabledNeverTriggers) {
  SelectorOptions o = makeOptions(0.0, 1);
  o.enabled = false;
  RangeFeatureSelector selector(o);
  for (double s : {1.0, 9.0, 1.0, 0.0}) EXPECT_FALSE(selector.push(s, true));
}

TEST(RangeFeatureSelector, MatchesBothConditionsOnRandomSeries) {
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<int> level(0, 6);  // few levels, so ties and plateaus occur
  std::bernoulli_distribution ranged(0.85), missing(0.05);
  size_t total = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 6;
    const double threshold = (trial % 4);
    std::vector<double> s(5 + trial % 40);
    std::vector<bool> r(s.size());
    for (size_t i = 0; i < s.size(); ++i) {
      s[i] = missing(rng) ? std::numeric_limits<double>::quiet_NaN() : level(rng);
      r[i] = ranged(rng);
    }
    const auto expected = oracle(s, threshold, n, r);
    EXPECT_EQ(run(s, threshold, n, r), expected) << "trial " << trial;
    total += expected.size();
  }
  EXPECT_GT(total, 100u);  // the random cases do exercise triggers
}

}  // namespace
}  // namespace sirvio
