#pragma once
// A seeded synthetic camera scene for senders, benchmarks and soak runs:
// bright obstacles on a darker noisy background, either parked exactly in
// chosen regions (known layouts, so a receiver's free sets can be checked)
// or drifting across the frame. frame(i) depends only on (seed, i), so any
// frame can be regenerated to compare against what a receiver decided.
// Not thread-safe; one instance per thread.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace tgboa::scene {

struct SceneStyle {
  int background_level = 45;
  int background_noise = 12;
  int object_level = 205;
  int object_noise = 12;
  int inset_px = 12;  // gap between a parked obstacle and its region's border
};

class ObstacleScene {
 public:
  // Layout mode: frame i shows layouts[(i / frames_per_layout) % n], each a
  // list of region ids of the 4x4 grid to fill (numbering of docs/design.md).
  static ObstacleScene layouts(int width_px, int height_px, std::vector<std::vector<int>> layouts,
                               int frames_per_layout, std::uint32_t seed, SceneStyle style = {});
  // Moving mode: `count` obstacles drifting and bouncing at up to
  // max_speed_px_per_frame.
  static ObstacleScene moving(int width_px, int height_px, int count, double max_speed_px_per_frame,
                              std::uint32_t seed, SceneStyle style = {});

  // Renders frame i into out (8-bit gray, width x height; reallocated only if the size differs).
  void render(std::uint64_t i, cv::Mat& out);
  // Layout mode: the blocked region ids of frame i (empty in moving mode).
  [[nodiscard]] const std::vector<int>& blocked_regions(std::uint64_t i) const;

  [[nodiscard]] int width_px() const noexcept { return width_px_; }
  [[nodiscard]] int height_px() const noexcept { return height_px_; }

 private:
  ObstacleScene(int width_px, int height_px, std::uint32_t seed, SceneStyle style);
  void background(std::uint64_t i, cv::Mat& out);

  struct Mover {
    double x, y, vx, vy;
    int half_w, half_h;
    bool ellipse;
  };
  int width_px_, height_px_;
  std::uint32_t seed_;
  SceneStyle style_;
  std::vector<std::vector<int>> layouts_;
  int frames_per_layout_ = 1;
  std::vector<Mover> movers_;
  cv::Mat noise_bank_;  // precomputed noise rows, so rendering is cheap
  cv::Mat shape_;
};

}  // namespace tgboa::scene
