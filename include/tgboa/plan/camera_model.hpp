#pragma once
// The pinhole model of docs/design.md (Geometry): a pixel (u, v) of a region
// centre maps to the target point (d, -(u - cx) d / fx, -(v - cy) d / fy) in
// the body frame (FLU: x forward along the optical axis, y left, z up). The
// paper gives no intrinsics; the defaults are fitted to its tables:
// fx = 1000 px, fy = 979.59 px, (cx, cy) the image centre and d = 10 m
// reproduce every vector of Tables 3-5.

#include <Eigen/Core>

#include "tgboa/plan/plan_params.hpp"
#include "tgboa/vision/otsu.hpp"

namespace tgboa::plan {

// The intrinsics the binarizer places the horizon with (vision::HorizonCamera).
[[nodiscard]] inline vision::HorizonCamera horizon_camera(const CameraParams& p) noexcept {
  return vision::HorizonCamera{.fx_px = p.fx_px, .fy_px = p.fy_px, .cx_px = p.cx_px, .cy_px = p.cy_px};
}

class CameraModel {
 public:
  CameraModel(const CameraParams& params, int width_px, int height_px) noexcept
      : fx_px_(params.fx_px), fy_px_(params.fy_px), cx_px_(params.cx_for(width_px)), cy_px_(params.cy_for(height_px)) {}

  // Body-frame point at forward distance distance_m seen at pixel (u, v).
  [[nodiscard]] Eigen::Vector3d target_point(double u_px, double v_px, double distance_m) const noexcept {
    return {distance_m, -(u_px - cx_px_) * distance_m / fx_px_, -(v_px - cy_px_) * distance_m / fy_px_};
  }
  // The inverse: pixel of a body-frame point in front of the camera (x > 0).
  [[nodiscard]] Eigen::Vector2d project(const Eigen::Vector3d& p_body) const noexcept {
    return {cx_px_ - fx_px_ * p_body.y() / p_body.x(), cy_px_ - fy_px_ * p_body.z() / p_body.x()};
  }

  [[nodiscard]] double fx_px() const noexcept { return fx_px_; }
  [[nodiscard]] double fy_px() const noexcept { return fy_px_; }
  [[nodiscard]] double cx_px() const noexcept { return cx_px_; }
  [[nodiscard]] double cy_px() const noexcept { return cy_px_; }

 private:
  double fx_px_, fy_px_, cx_px_, cy_px_;
};

}  // namespace tgboa::plan
