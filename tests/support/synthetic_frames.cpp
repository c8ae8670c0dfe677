#include "support/synthetic_frames.hpp"

#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

namespace tgboa::testing {

namespace {

void fill_background(cv::Mat& img, std::mt19937& rng, const FrameStyle& s) {
  std::uniform_int_distribution<int> noise(-s.background_noise, s.background_noise);
  for (int y = 0; y < img.rows; ++y) {
    auto* row = img.ptr<std::uint8_t>(y);
    for (int x = 0; x < img.cols; ++x) row[x] = cv::saturate_cast<std::uint8_t>(s.background_level + noise(rng));
  }
}

// Paints object pixels of `shape` (non-zero) with noisy bright values.
void paint_objects(cv::Mat& img, const cv::Mat& shape, std::mt19937& rng, const FrameStyle& s) {
  std::uniform_int_distribution<int> noise(-s.object_noise, s.object_noise);
  for (int y = 0; y < img.rows; ++y) {
    auto* row = img.ptr<std::uint8_t>(y);
    const auto* m = shape.ptr<std::uint8_t>(y);
    for (int x = 0; x < img.cols; ++x) {
      if (m[x] != 0) row[x] = cv::saturate_cast<std::uint8_t>(s.object_level + noise(rng));
    }
  }
}

}  // namespace

cv::Mat frame_with_objects_in(const vision::RegionGrid& grid, const std::vector<int>& region_ids, std::uint32_t seed,
                              const FrameStyle& style) {
  std::mt19937 rng(seed);
  cv::Mat img(grid.height_px(), grid.width_px(), CV_8UC1);
  fill_background(img, rng, style);
  cv::Mat shape = cv::Mat::zeros(img.size(), CV_8UC1);
  for (const int id : region_ids) {
    if (id < 1 || id > grid.region_count()) throw std::out_of_range("no region R" + std::to_string(id));
    const auto& r = grid.region(id - 1).rect;
    const cv::Rect rect(r.x_px + style.inset_px, r.y_px + style.inset_px, r.width_px - 2 * style.inset_px,
                        r.height_px - 2 * style.inset_px);
    cv::rectangle(shape, rect, cv::Scalar(255), cv::FILLED);
  }
  paint_objects(img, shape, rng, style);
  return img;
}

cv::Mat random_object_frame(int width_px, int height_px, int objects, std::uint32_t seed, const FrameStyle& style) {
  std::mt19937 rng(seed);
  cv::Mat img(height_px, width_px, CV_8UC1);
  fill_background(img, rng, style);
  cv::Mat shape = cv::Mat::zeros(img.size(), CV_8UC1);
  std::uniform_int_distribution<int> ux(0, width_px - 1);
  std::uniform_int_distribution<int> uy(0, height_px - 1);
  std::uniform_int_distribution<int> size(std::max(2, width_px / 40), std::max(3, width_px / 8));
  std::uniform_int_distribution<int> kind(0, 1);
  std::uniform_int_distribution<int> angle(0, 179);
  for (int i = 0; i < objects; ++i) {
    const cv::Point c(ux(rng), uy(rng));
    const int a = size(rng);
    const int b = size(rng);
    if (kind(rng) == 0) {
      cv::ellipse(shape, c, cv::Size(a, b), angle(rng), 0, 360, cv::Scalar(255), cv::FILLED, cv::LINE_8);
    } else {
      cv::rectangle(shape, cv::Rect(c.x - a / 2, c.y - b / 2, a, b), cv::Scalar(255), cv::FILLED);
    }
  }
  paint_objects(img, shape, rng, style);
  return img;
}

cv::Mat random_noise_frame(int width_px, int height_px, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> level(0, 255);
  cv::Mat img(height_px, width_px, CV_8UC1);
  for (int y = 0; y < img.rows; ++y) {
    auto* row = img.ptr<std::uint8_t>(y);
    for (int x = 0; x < img.cols; ++x) row[x] = static_cast<std::uint8_t>(level(rng));
  }
  return img;
}

std::vector<cv::Mat> random_histogram_frames(int count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<cv::Mat> frames;
  for (int n = 0; n < count; ++n) {
    const int w = 1 + static_cast<int>(rng() % 200);
    const int h = 1 + static_cast<int>(rng() % 120);
    const int lo = static_cast<int>(rng() % 256);
    const int hi = lo + static_cast<int>(rng() % (256 - lo));
    std::uniform_int_distribution<int> a(lo, hi);
    std::uniform_int_distribution<int> b(0, 255);
    cv::Mat m(h, w, CV_8UC1);
    const int mix = static_cast<int>(rng() % 4);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        m.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(static_cast<int>(rng() % 4) < mix ? b(rng) : a(rng));
      }
    }
    frames.push_back(m);
  }
  return frames;
}

std::vector<int> paper_experiment_blocked(int experiment) {
  switch (experiment) {
    case 1: return {1, 9, 10, 11, 12, 13};  // Section 3.1, Figure 6a
    case 2: return {2, 9, 10, 11, 12, 13};  // Section 3.2, Figure 8a
    case 3: return {1, 8};                  // Section 3.3, Figure 10a
    default: throw std::out_of_range("the paper has experiments 1-3");
  }
}

}  // namespace tgboa::testing
