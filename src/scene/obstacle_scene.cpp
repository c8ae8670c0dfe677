#include "tgboa/scene/obstacle_scene.hpp"

#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

namespace tgboa::scene {

namespace {
// Cell rectangle of a region id in the 4x4 grid (numbering of docs/design.md).
cv::Rect region_rect(int id, int w, int h) {
  static constexpr int kCell[14][2] = {{0, 0}, {-1, -1}, {1, 3}, {0, 3}, {0, 2}, {0, 1}, {0, 0}, {1, 0},
                                       {2, 0}, {3, 0},   {3, 1}, {3, 2}, {3, 3}, {2, 3}};
  if (id < 1 || id > 13) throw std::out_of_range("region ids are 1..13");
  auto cx = [w](int c) { return c * w / 4; };
  auto cy = [h](int r) { return r * h / 4; };
  if (id == 1) return {cx(1), cy(1), cx(3) - cx(1), cy(3) - cy(1)};
  const int r = kCell[id][0];
  const int c = kCell[id][1];
  return {cx(c), cy(r), cx(c + 1) - cx(c), cy(r + 1) - cy(r)};
}
}  // namespace

ObstacleScene::ObstacleScene(int width_px, int height_px, std::uint32_t seed, SceneStyle style)
    : width_px_(width_px), height_px_(height_px), seed_(seed), style_(style) {
  if (width_px < 16 || height_px < 16) throw std::invalid_argument("scene must be at least 16x16");
  // A bank of noise twice the frame height; frame i starts at a seeded row offset.
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> n(-style.background_noise, style.background_noise);
  noise_bank_.create(2 * height_px, width_px, CV_8UC1);
  for (int y = 0; y < noise_bank_.rows; ++y) {
    auto* row = noise_bank_.ptr<std::uint8_t>(y);
    for (int x = 0; x < width_px; ++x) row[x] = cv::saturate_cast<std::uint8_t>(style.background_level + n(rng));
  }
}

ObstacleScene ObstacleScene::layouts(int width_px, int height_px, std::vector<std::vector<int>> layouts,
                                     int frames_per_layout, std::uint32_t seed, SceneStyle style) {
  if (layouts.empty()) throw std::invalid_argument("at least one layout");
  ObstacleScene s(width_px, height_px, seed, style);
  for (const auto& l : layouts) {
    for (const int id : l) (void)region_rect(id, width_px, height_px);  // validates ids
  }
  s.layouts_ = std::move(layouts);
  s.frames_per_layout_ = std::max(1, frames_per_layout);
  return s;
}

ObstacleScene ObstacleScene::moving(int width_px, int height_px, int count, double max_speed_px_per_frame,
                                    std::uint32_t seed, SceneStyle style) {
  ObstacleScene s(width_px, height_px, seed, style);
  std::mt19937 rng(seed ^ 0x9e3779b9u);
  std::uniform_real_distribution<double> ux(0, width_px), uy(0, height_px);
  std::uniform_real_distribution<double> v(-max_speed_px_per_frame, max_speed_px_per_frame);
  std::uniform_int_distribution<int> size(std::max(3, width_px / 40), std::max(4, width_px / 9));
  std::uniform_int_distribution<int> kind(0, 1);
  for (int i = 0; i < count; ++i) s.movers_.push_back({ux(rng), uy(rng), v(rng), v(rng), size(rng), size(rng), kind(rng) == 1});
  return s;
}

void ObstacleScene::background(std::uint64_t i, cv::Mat& out) {
  out.create(height_px_, width_px_, CV_8UC1);
  const int offset = static_cast<int>((i * 7919u + seed_) % static_cast<std::uint64_t>(height_px_));
  noise_bank_.rowRange(offset, offset + height_px_).copyTo(out);
}

void ObstacleScene::render(std::uint64_t i, cv::Mat& out) {
  background(i, out);
  shape_.create(height_px_, width_px_, CV_8UC1);
  shape_.setTo(0);
  if (!layouts_.empty()) {
    for (const int id : blocked_regions(i)) {
      const cv::Rect r = region_rect(id, width_px_, height_px_);
      cv::rectangle(shape_, cv::Rect(r.x + style_.inset_px, r.y + style_.inset_px, r.width - 2 * style_.inset_px,
                                     r.height - 2 * style_.inset_px),
                    cv::Scalar(255), cv::FILLED);
    }
  } else {
    const double t = static_cast<double>(i);
    for (const Mover& m : movers_) {
      // Bounce off the borders: position is a triangle wave of time.
      auto tri = [](double p, double len) {
        const double period = 2.0 * len;
        double q = std::fmod(p, period);
        if (q < 0) q += period;
        return q < len ? q : period - q;
      };
      const cv::Point c(static_cast<int>(tri(m.x + m.vx * t, width_px_)), static_cast<int>(tri(m.y + m.vy * t, height_px_)));
      if (m.ellipse) {
        cv::ellipse(shape_, c, cv::Size(m.half_w, m.half_h), 0, 0, 360, cv::Scalar(255), cv::FILLED);
      } else {
        cv::rectangle(shape_, cv::Rect(c.x - m.half_w, c.y - m.half_h, 2 * m.half_w, 2 * m.half_h), cv::Scalar(255),
                      cv::FILLED);
      }
    }
  }
  // Objects: bright level plus the (shifted) background noise as texture.
  const int lift = style_.object_level - style_.background_level;
  for (int y = 0; y < height_px_; ++y) {
    auto* row = out.ptr<std::uint8_t>(y);
    const auto* m = shape_.ptr<std::uint8_t>(y);
    for (int x = 0; x < width_px_; ++x) {
      if (m[x] != 0) row[x] = cv::saturate_cast<std::uint8_t>(row[x] + lift);
    }
  }
}

const std::vector<int>& ObstacleScene::blocked_regions(std::uint64_t i) const {
  static const std::vector<int> kNone;
  if (layouts_.empty()) return kNone;
  return layouts_[static_cast<std::size_t>((i / static_cast<std::uint64_t>(frames_per_layout_)) % layouts_.size())];
}

}  // namespace tgboa::scene
