#pragma once
// The camera that looks at a simulated World: it renders what the vision
// stage would see from the drone's pose, in one of two styles
// (RenderParams::style): flat, bright filled obstacle silhouettes on a darker
// noisy background (the look of scene::ObstacleScene, which the vision
// defaults are tuned on); or natural, sky, textured ground, sun-shaded
// obstacles and a sensor model (docs/world.md).
//
// The camera looks along body x with the pinhole model of plan::CameraModel
// (u = cx - fx y / x, v = cy - fy z / x in the camera frame, FLU). On a
// gimbal (the default) it stays level whatever the roll and pitch and turns
// with the body's yaw; on the body it rolls and pitches with it. Faces are
// clipped against the near plane before projection and against the image
// (plus a small guard band) after it, so objects beside, behind or around the
// camera never produce huge or undefined pixel coordinates. A camera inside
// an obstacle sees only obstacle.
//
// Every render also gives the truth: which pixels show which obstacle
// (truth_labels(), nearest obstacle wins) and their union (truth_mask()).
//
// Flat render() allocates nothing once out and the scratch buffers have their
// size; natural render() leaves its blurs to OpenCV, whose filters may take
// scratch memory. Not thread-safe; one instance per thread.

#include <array>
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

// Where the camera is and how the body is turned (roll, pitch, yaw about
// world x, y, z, applied z-y-x as the dynamics do).
struct CameraPose {
  Eigen::Vector3d p_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d euler_rad = Eigen::Vector3d::Zero();
  // Rates of roll, pitch and yaw for the natural style's motion blur (zero:
  // none). A gimbal cancels roll and pitch: only the yaw rate smears then.
  Eigen::Vector3d rates_rad_s = Eigen::Vector3d::Zero();
};

class WorldCamera {
 public:
  // Throws core::ConfigError for bad params (validate()), std::invalid_argument
  // for an image smaller than 16 x 16 or larger than 16384 x 16384.
  WorldCamera(const plan::CameraParams& camera, int width_px, int height_px, const RenderParams& params,
              std::uint32_t seed);

  // Renders the view from pose into out_gray: 8-bit, width x height,
  // reallocated only if its size or type differs. Flat: the noise depends
  // only on (seed, frame_index). Natural: so does the sensor noise, and the
  // auto-exposure also on the frames rendered before (a flight's frames in
  // order give the same pictures every time). A non-finite pose renders no
  // obstacle.
  void render(const World& world, const CameraPose& pose, std::uint64_t frame_index, cv::Mat& out_gray);
  // The level view from p_world with heading yaw_rad (about world z, 0 looks
  // along world x), whatever the mount.
  void render(const World& world, const Eigen::Vector3d& p_world, double yaw_rad, std::uint64_t frame_index,
              cv::Mat& out_gray);

  // The truth of the last render: 255 where an obstacle is seen, 0 elsewhere
  // (8-bit), and which one (16-bit: obstacle index + 1, 0 for none).
  [[nodiscard]] const cv::Mat& truth_mask() const noexcept { return mask_; }
  [[nodiscard]] const cv::Mat& truth_labels() const noexcept { return labels_; }
  // The exposure the last natural render used (1 without auto-exposure).
  [[nodiscard]] double exposure() const noexcept { return exposure_; }
  // The seeded sun (unit vector towards it, world frame) of the natural style.
  [[nodiscard]] const Eigen::Vector3d& sun_direction() const noexcept { return sun_world_; }

  // The obstacles render() would draw from this pose, with their pixel
  // bounding boxes, in world order (for tests and overlays; allocates).
  [[nodiscard]] std::vector<ProjectedBox> projected_boxes(const World& world, const Eigen::Vector3d& p_world,
                                                          double yaw_rad);
  [[nodiscard]] std::vector<ProjectedBox> projected_boxes(const World& world, const CameraPose& pose);

  [[nodiscard]] const plan::CameraModel& model() const noexcept { return model_; }
  [[nodiscard]] int width_px() const noexcept { return width_px_; }
  [[nodiscard]] int height_px() const noexcept { return height_px_; }

 private:
  // What a face is painted with besides the truth mask (natural style).
  struct FacePaint {
    std::uint16_t label = 0;  // obstacle index + 1; 0: the mask alone
    float radiance = 0.0f;    // grey levels at unit exposure
  };
  // The camera frame's axes in the world frame (columns: forward, left, up).
  [[nodiscard]] static Eigen::Matrix3d camera_axes(const CameraPose& pose, CameraMount mount) noexcept;
  void render_as(const World& world, const CameraPose& pose, CameraMount mount, std::uint64_t frame_index,
                 cv::Mat& out_gray);
  [[nodiscard]] std::vector<ProjectedBox> boxes_as(const World& world, const CameraPose& pose, CameraMount mount);
  // Fills mask_ and labels_ (and, when natural, radiance_), nearest
  // obstacle last, where obstacles are seen; returns boxes if asked.
  void draw_obstacles(const World& world, const CameraPose& pose, CameraMount mount,
                      std::vector<ProjectedBox>* boxes);
  // Clips poly_cam_ (camera frame) against the near plane, projects it, clips
  // it against the guard band and fills it; grows *bounds.
  void fill_face(cv::Rect* bounds, const FacePaint& paint);
  // Natural style: sky and ground into radiance_ (before the obstacles).
  void draw_background(const Eigen::Vector3d& p_world, const Eigen::Matrix3d& axes);
  // Natural style: per-pixel shading of a sphere and the obstacles' textures.
  void shade_sphere(const Obstacle& o, std::uint16_t label, const cv::Rect& bounds, const Eigen::Vector3d& p_world,
                    const Eigen::Matrix3d& axes, float albedo);
  // Natural style: radiance_ through the sensor into out_gray.
  void expose(const CameraPose& pose, CameraMount mount, std::uint64_t frame_index, cv::Mat& out_gray);
  void build_natural();

  plan::CameraModel model_;
  int width_px_, height_px_;
  RenderParams params_;
  std::uint32_t seed_;
  cv::Mat background_bank_;  // flat: precomputed noise, 2 x height rows, so rendering is a copy
  cv::Mat object_bank_;
  cv::Mat mask_;
  cv::Mat labels_;
  std::vector<Eigen::Vector3d> poly_cam_, clip_cam_;
  std::vector<Eigen::Vector2d> poly_px_, clip_px_;
  std::vector<cv::Point> points_fixed_;
  // Natural style (empty for flat).
  cv::Mat radiance_;                 // CV_32F, grey levels at unit exposure
  cv::Mat scratch_;                  // CV_32F, the exposed signal
  cv::Mat sigma_;                    // CV_32F, the noise per pixel
  std::vector<cv::Mat> ground_mips_;  // CV_8U tileable texture codes, halved per level
  std::array<float, 256> ground_code_level_{};  // code -> lit ground brightness
  cv::Mat cloud_texture_;            // CV_8U tileable, cloud density x 255
  cv::Mat obstacle_texture_;         // CV_32F, zero-mean relative texture, screen space, 2 x the image
  cv::Mat vignette_;                 // CV_32F gain per pixel
  cv::Mat noise_bank_;               // CV_32F standard normal, 2 x height rows
  // Per label (obstacle index + 1) of the last natural render: texture
  // amplitude and offset into obstacle_texture_; grown, never shrunk.
  std::vector<float> texture_contrast_;
  std::vector<cv::Point> texture_offset_;
  std::vector<std::pair<double, std::size_t>> order_;  // (distance, index), farthest first
  Eigen::Vector3d sun_world_ = Eigen::Vector3d::UnitZ();
  double exposure_ = 1.0;
  bool exposure_started_ = false;
};

}  // namespace tgboa::world
