#pragma once
// The camera that looks at a simulated World: it renders what the vision
// stage would see, bright filled obstacle silhouettes on a darker noisy
// background (the look of scene::ObstacleScene, which the vision defaults are
// tuned on), from the drone's position and yaw.
//
// The camera is on a gimbal: level whatever the roll and pitch, turned with
// the body's yaw, looking along body x, with the pinhole model of
// plan::CameraModel (u = cx - fx y / x, v = cy - fy z / x in the level camera
// frame). Faces are clipped against the near plane before projection and
// against the image (plus a small guard band) after it, so objects beside,
// behind or around the camera never produce huge or undefined pixel
// coordinates. A camera inside an obstacle sees only obstacle.
//
// render() allocates nothing once out and the scratch buffers have their size.
// Not thread-safe; one instance per thread.

#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "tgboa/plan/camera_model.hpp"
#include "tgboa/world/render_params.hpp"
#include "tgboa/world/world.hpp"

namespace tgboa::world {

// The pixel bounding box (clipped to the image) of one drawn obstacle.
struct ProjectedBox {
  std::size_t obstacle_index;
  cv::Rect box_px;
};

class WorldCamera {
 public:
  // Throws core::ConfigError for bad params (validate()), std::invalid_argument
  // for an image smaller than 16 x 16 or larger than 16384 x 16384.
  WorldCamera(const plan::CameraParams& camera, int width_px, int height_px, const RenderParams& params,
              std::uint32_t seed);

  // Renders the view from p_world with heading yaw_rad (about world z, 0 looks
  // along world x) into out_gray: 8-bit, width x height, reallocated only if
  // its size or type differs. The noise depends only on (seed, frame_index).
  // A non-finite pose renders the background alone.
  void render(const World& world, const Eigen::Vector3d& p_world, double yaw_rad, std::uint64_t frame_index,
              cv::Mat& out_gray);

  // The obstacles render() would draw from this pose, with their pixel
  // bounding boxes, in world order (for tests and overlays; allocates).
  [[nodiscard]] std::vector<ProjectedBox> projected_boxes(const World& world, const Eigen::Vector3d& p_world,
                                                          double yaw_rad);

  [[nodiscard]] const plan::CameraModel& model() const noexcept { return model_; }
  [[nodiscard]] int width_px() const noexcept { return width_px_; }
  [[nodiscard]] int height_px() const noexcept { return height_px_; }

 private:
  struct Pose;
  // Fills mask_ with 255 where an obstacle is seen; returns boxes if asked.
  void draw_mask(const World& world, const Eigen::Vector3d& p_world, double yaw_rad, std::vector<ProjectedBox>* boxes);
  // Clips poly_cam_ (camera frame) against the near plane, projects it, clips
  // it against the guard band and fills it into mask_; grows *bounds.
  void fill_face(cv::Rect* bounds);

  plan::CameraModel model_;
  int width_px_, height_px_;
  RenderParams params_;
  std::uint32_t seed_;
  cv::Mat background_bank_;  // precomputed noise, 2 x height rows, so rendering is a copy
  cv::Mat object_bank_;
  cv::Mat mask_;
  std::vector<Eigen::Vector3d> poly_cam_, clip_cam_;
  std::vector<Eigen::Vector2d> poly_px_, clip_px_;
  std::vector<cv::Point> points_fixed_;
};

}  // namespace tgboa::world
