#include "tgboa/bench/stock_chain.hpp"

#include <chrono>
#include <opencv2/imgproc.hpp>

#include "elapsed.hpp"

namespace tgboa::bench {

namespace {

using detail::since_ns;

}  // namespace

StockChain::StockChain(const vision::VisionParams& params) : params_(params) {}

int StockChain::threshold(const cv::Mat& gray) {
  const int type = params_.polarity == vision::Polarity::kBright ? cv::THRESH_BINARY : cv::THRESH_BINARY_INV;
  return static_cast<int>(cv::threshold(gray, mask_, 0, 255, type | cv::THRESH_OTSU));
}

int StockChain::label(const cv::Mat& mask) {
  objects_ = cv::connectedComponentsWithStats(mask, labels_, stats_, centroids_, 8, CV_32S) - 1;
  return objects_;
}

void StockChain::erase_small_objects(cv::Mat& mask) {
  if (params_.min_object_area_px <= 0) return;
  // Objects below the minimum area are erased before counting, as the paper's filter does.
  const int n = objects_ + 1;
  keep_lut_.create(1, n, CV_8U);
  for (int i = 0; i < n; ++i) {
    keep_lut_.at<std::uint8_t>(i) =
        i > 0 && stats_.at<int>(i, cv::CC_STAT_AREA) >= params_.min_object_area_px ? 255 : 0;
  }
  for (int y = 0; y < mask.rows; ++y) {
    const int* l = labels_.ptr<int>(y);
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) m[x] = keep_lut_.at<std::uint8_t>(l[x]);
  }
}

void StockChain::count(const cv::Mat& mask, const vision::RegionGrid& grid) {
  counts_.resize(static_cast<std::size_t>(grid.region_count()));
  free_ = {};
  for (int i = 0; i < grid.region_count(); ++i) {
    const vision::PixelRect& r = grid.region(i).rect;
    const int c = cv::countNonZero(mask(cv::Rect(r.x_px, r.y_px, r.width_px, r.height_px)));
    counts_[static_cast<std::size_t>(i)] = c;
    if (c <= params_.overlap_tolerance_px) free_[static_cast<std::size_t>(i / 64)] |= std::uint64_t{1} << (i % 64);
  }
}

int StockChain::run(const cv::Mat& gray, const vision::RegionGrid& grid, StockStepTimes* times) {
  if (times == nullptr) {
    const int t = threshold(gray);
    label(mask_);
    erase_small_objects(mask_);
    count(mask_, grid);
    return t;
  }
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  const int t = threshold(gray);
  const Clock::time_point t1 = Clock::now();
  label(mask_);
  const Clock::time_point t2 = Clock::now();
  erase_small_objects(mask_);
  count(mask_, grid);
  const Clock::time_point t3 = Clock::now();
  *times = {since_ns(t0, t1), since_ns(t1, t2), since_ns(t2, t3)};
  return t;
}

}  // namespace tgboa::bench
