#include "frontend/grid_fast_detector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

namespace sirvio {
namespace {

// FAST tests a circle of radius 3, so it skips that border of the image it is given.
constexpr int kFastRadius = 3;

struct Candidate {
  cv::Point2f pt;
  float response;
};

}  // namespace

GridFastDetector::GridFastDetector(const FrontendOptions& options) : options_(options) {}

std::vector<cv::Point2f> GridFastDetector::detect(const cv::Mat& image,
                                                  const std::vector<cv::Point2f>& existing,
                                                  int budget,
                                                  const std::vector<cv::Point2f>& masked_only) const {
  std::vector<cv::Point2f> out;
  if (budget <= 0) return out;
  const int rows = options_.grid_rows, cols = options_.grid_cols;
  const int tiles = rows * cols;
  const int share = (options_.max_features + tiles - 1) / tiles;
  const double border = std::max(options_.border_px, static_cast<double>(kFastRadius));
  const float min_d = static_cast<float>(options_.min_distance_px);
  const int radius = static_cast<int>(std::ceil(options_.min_distance_px));

  // Occupancy mask: 0 near a taken point, so that new corners keep their distance.
  cv::Mat free(image.size(), CV_8UC1, cv::Scalar(255));
  std::vector<int> count(tiles, 0);
  auto tileOf = [&](const cv::Point2f& p) {
    const int c = std::clamp(static_cast<int>(p.x * cols / image.cols), 0, cols - 1);
    const int r = std::clamp(static_cast<int>(p.y * rows / image.rows), 0, rows - 1);
    return r * cols + c;
  };
  auto mask = [&](const cv::Point2f& p) {
    if (radius > 0) cv::circle(free, cv::Point(cvRound(p.x), cvRound(p.y)), radius, 0, -1);
  };
  auto take = [&](const cv::Point2f& p) {
    mask(p);
    ++count[tileOf(p)];
  };
  for (const auto& p : existing) take(p);
  for (const auto& p : masked_only) mask(p);

  // Candidates of every tile below its share, strongest first.
  std::vector<std::vector<Candidate>> candidates(tiles);
  std::vector<cv::KeyPoint> keypoints;
  for (int tile = 0; tile < tiles; ++tile) {
    if (count[tile] >= share) continue;
    const int r = tile / cols, c = tile % cols;
    const cv::Rect cell(c * image.cols / cols, r * image.rows / rows,
                        (c + 1) * image.cols / cols - c * image.cols / cols,
                        (r + 1) * image.rows / rows - r * image.rows / rows);
    // Widen by FAST's radius so that corners on the cell's edge are found once, by this cell.
    const cv::Rect search =
        cv::Rect(cell.x - kFastRadius, cell.y - kFastRadius, cell.width + 2 * kFastRadius,
                 cell.height + 2 * kFastRadius) &
        cv::Rect(0, 0, image.cols, image.rows);
    keypoints.clear();
    cv::FAST(image(search), keypoints, options_.fast_threshold, true);
    auto& list = candidates[tile];
    for (const auto& kp : keypoints) {
      const cv::Point2f p(kp.pt.x + search.x, kp.pt.y + search.y);
      if (!cell.contains(cv::Point(cvRound(p.x), cvRound(p.y)))) continue;
      if (p.x < border || p.y < border || p.x > image.cols - 1 - border ||
          p.y > image.rows - 1 - border)
        continue;
      list.push_back({p, kp.response});
    }
    std::sort(list.begin(), list.end(),
              [](const Candidate& a, const Candidate& b) { return a.response > b.response; });
  }

  // Round robin, one corner per tile and round, emptiest tiles first: the budget spreads over
  // the image instead of filling the first tiles.
  std::vector<int> order(tiles);
  for (int i = 0; i < tiles; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return count[a] < count[b]; });
  std::vector<size_t> next(tiles, 0);
  bool progress = true;
  while (budget > 0 && progress) {
    progress = false;
    for (int tile : order) {
      if (budget <= 0) break;
      if (count[tile] >= share) continue;
      auto& list = candidates[tile];
      while (next[tile] < list.size()) {
        const cv::Point2f p = list[next[tile]++].pt;
        if (min_d > 0.0f && free.at<uint8_t>(cvRound(p.y), cvRound(p.x)) == 0) continue;
        out.push_back(p);
        take(p);
        --budget;
        progress = true;
        break;
      }
    }
  }
  return out;
}

}  // namespace sirvio
