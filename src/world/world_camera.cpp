#include "tgboa/world/world_camera.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

#include "seeded_uniform.hpp"

namespace tgboa::world {

namespace {
constexpr int kPoleSides = 16;
constexpr int kSphereSides = 24;
// Sub-pixel bits of the fixed-point polygon vertices given to OpenCV.
constexpr int kShiftBits = 4;
constexpr double kShiftScale = 1 << kShiftBits;
// Projected polygons are clipped to the image plus this margin, which keeps
// every vertex a small integer and cannot change which pixels are filled.
constexpr double kGuardBandPx = 2.0;

// Sutherland-Hodgman against one half-space `keep(p) >= 0`, linear along edges.
template <class P, class Side>
void clip_polygon(const std::vector<P>& in, std::vector<P>& out, Side side) {
  out.clear();
  const std::size_t n = in.size();
  for (std::size_t i = 0; i < n; ++i) {
    const P& a = in[i];
    const P& b = in[(i + 1) % n];
    const double da = side(a);
    const double db = side(b);
    if (da >= 0.0) out.push_back(a);
    if ((da >= 0.0) != (db >= 0.0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
}
}  // namespace

void RenderParams::validate() const {
  if (!(near_plane_m < sensing_range_m)) {
    throw core::ConfigError("render.near_plane_m", fmt::format("{} m must be below render.sensing_range_m = {} m",
                                                               core::format_number(near_plane_m),
                                                               core::format_number(sensing_range_m)));
  }
  if (object_level <= background_level) {
    throw core::ConfigError("render.object_level",
                            fmt::format("{} must be above render.background_level = {}: the vision stage takes the "
                                        "bright class for objects",
                                        object_level, background_level));
  }
}

WorldCamera::WorldCamera(const plan::CameraParams& camera, int width_px, int height_px, const RenderParams& params,
                         std::uint32_t seed)
    : model_(camera, width_px, height_px), width_px_(width_px), height_px_(height_px), params_(params), seed_(seed) {
  params_.validate();
  if (width_px < 16 || height_px < 16 || width_px > 16384 || height_px > 16384) {
    throw std::invalid_argument("world camera image must be between 16x16 and 16384x16384 pixels");
  }
  // Noise banks twice the frame height; frame i starts at a seeded row
  // offset, so a frame costs two copies (the approach of scene::ObstacleScene).
  std::mt19937 rng(seed);
  auto fill_bank = [&](cv::Mat& bank, int level, int amplitude) {
    bank.create(2 * height_px, width_px, CV_8UC1);
    for (int y = 0; y < bank.rows; ++y) {
      auto* row = bank.ptr<std::uint8_t>(y);
      for (int x = 0; x < width_px; ++x) {
        row[x] = cv::saturate_cast<std::uint8_t>(level + detail::symmetric_int(rng, amplitude));
      }
    }
  };
  fill_bank(background_bank_, params_.background_level, params_.background_noise);
  fill_bank(object_bank_, params_.object_level, params_.object_noise);
  mask_.create(height_px, width_px, CV_8UC1);
  poly_cam_.reserve(2 * kSphereSides);
  clip_cam_.reserve(2 * kSphereSides);
  poly_px_.reserve(2 * kSphereSides);
  clip_px_.reserve(2 * kSphereSides);
  points_fixed_.reserve(2 * kSphereSides);
}

void WorldCamera::render(const World& world, const Eigen::Vector3d& p_world, double yaw_rad,
                         std::uint64_t frame_index, cv::Mat& out_gray) {
  draw_mask(world, p_world, yaw_rad, nullptr);
  const auto rows = static_cast<std::uint64_t>(height_px_);
  const int background_row = static_cast<int>((frame_index * 7919u + seed_) % rows);
  const int object_row = static_cast<int>((frame_index * 104729u + seed_ * 31u + 17u) % rows);
  out_gray.create(height_px_, width_px_, CV_8UC1);
  background_bank_.rowRange(background_row, background_row + height_px_).copyTo(out_gray);
  object_bank_.rowRange(object_row, object_row + height_px_).copyTo(out_gray, mask_);
}

std::vector<ProjectedBox> WorldCamera::projected_boxes(const World& world, const Eigen::Vector3d& p_world,
                                                       double yaw_rad) {
  std::vector<ProjectedBox> boxes;
  draw_mask(world, p_world, yaw_rad, &boxes);
  return boxes;
}

void WorldCamera::draw_mask(const World& world, const Eigen::Vector3d& p_world, double yaw_rad,
                            std::vector<ProjectedBox>* boxes) {
  mask_.setTo(0);
  if (!p_world.allFinite() || !std::isfinite(yaw_rad)) return;
  const double c = std::cos(yaw_rad);
  const double s = std::sin(yaw_rad);
  // World -> level camera frame: translate to the camera, then undo the yaw.
  auto to_cam = [&](const Eigen::Vector3d& q_world) {
    const Eigen::Vector3d d = q_world - p_world;
    return Eigen::Vector3d(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  };
  const cv::Rect image(0, 0, width_px_, height_px_);

  for (std::size_t index = 0; index < world.obstacles.size(); ++index) {
    const Obstacle& o = world.obstacles[index];
    const double distance_m = o.signed_distance_m(p_world);
    if (!(distance_m <= params_.sensing_range_m)) continue;  // also skips NaN
    cv::Rect bounds;
    bool inside = distance_m < 0.0;
    switch (o.shape) {
      case Obstacle::Shape::kBox: {
        // Only faces turned towards the camera: for a convex solid they cover the silhouette.
        const Eigen::Vector3d& h = o.half_extents_m;
        for (int axis = 0; axis < 3 && !inside; ++axis) {
          for (const double sign : {-1.0, 1.0}) {
            if (!(sign * (p_world[axis] - o.center_m[axis]) > h[axis])) continue;
            const int a1 = (axis + 1) % 3;
            const int a2 = (axis + 2) % 3;
            poly_cam_.clear();
            constexpr std::array<std::pair<double, double>, 4> kCorners{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};
            for (const auto& [s1, s2] : kCorners) {
              Eigen::Vector3d q = o.center_m;
              q[axis] += sign * h[axis];
              q[a1] += s1 * h[a1];
              q[a2] += s2 * h[a2];
              poly_cam_.push_back(to_cam(q));
            }
            fill_face(&bounds);
          }
        }
        break;
      }
      case Obstacle::Shape::kPole: {
        // A prism circumscribing the cylinder, so the drawn silhouette never
        // understates the obstacle; its faces are tangent at radius_m.
        const double vertex_r = o.radius_m / std::cos(std::numbers::pi / kPoleSides);
        auto corner = [&](int k, double z) {
          const double t = 2.0 * std::numbers::pi * (k + 0.5) / kPoleSides;
          return Eigen::Vector3d(o.center_m.x() + vertex_r * std::cos(t), o.center_m.y() + vertex_r * std::sin(t), z);
        };
        bool any_side = false;
        for (int k = 0; k < kPoleSides && !inside; ++k) {
          const double t = 2.0 * std::numbers::pi * (k + 1) / kPoleSides;  // the face normal, between corners k, k+1
          const double along =
              (p_world.x() - o.center_m.x()) * std::cos(t) + (p_world.y() - o.center_m.y()) * std::sin(t);
          if (!(along > o.radius_m)) continue;
          any_side = true;
          poly_cam_.clear();
          poly_cam_.push_back(to_cam(corner(k, 0.0)));
          poly_cam_.push_back(to_cam(corner(k + 1, 0.0)));
          poly_cam_.push_back(to_cam(corner(k + 1, o.height_m)));
          poly_cam_.push_back(to_cam(corner(k, o.height_m)));
          fill_face(&bounds);
        }
        const bool above = p_world.z() > o.height_m;
        const bool below = p_world.z() < 0.0;
        // Between the cylinder and the prism's corners: inside what is drawn.
        if (!any_side && !above && !below) inside = true;
        if ((above || below) && !inside) {
          poly_cam_.clear();
          for (int k = 0; k < kPoleSides; ++k) poly_cam_.push_back(to_cam(corner(k, above ? o.height_m : 0.0)));
          fill_face(&bounds);
        }
        break;
      }
      case Obstacle::Shape::kSphere: {
        // The silhouette is the tangent cone from the camera; its section by
        // the plane through the centre (perpendicular to the axis) is a disk
        // of radius d r / sqrt(d^2 - r^2). Drawn as a circumscribed polygon.
        const Eigen::Vector3d axis = to_cam(o.center_m);
        const double d = axis.norm();
        const double slack = d * d - o.radius_m * o.radius_m;
        if (!(slack > 1e-12 * d * d)) {
          inside = true;  // on the surface: the sphere fills half the view or more
          break;
        }
        const double section_r = d * o.radius_m / std::sqrt(slack) / std::cos(std::numbers::pi / kSphereSides);
        const Eigen::Vector3d n = axis / d;
        // Any unit vector not parallel to n seeds the section's basis.
        const Eigen::Vector3d seed_dir = std::abs(n.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
        const Eigen::Vector3d e1 = n.cross(seed_dir).normalized();
        const Eigen::Vector3d e2 = n.cross(e1);
        poly_cam_.clear();
        for (int k = 0; k < kSphereSides; ++k) {
          const double t = 2.0 * std::numbers::pi * k / kSphereSides;
          poly_cam_.push_back(axis + section_r * (std::cos(t) * e1 + std::sin(t) * e2));
        }
        fill_face(&bounds);
        break;
      }
    }
    if (inside) {
      mask_.setTo(255);
      bounds = image;
    }
    if (boxes != nullptr && !bounds.empty()) boxes->push_back({index, bounds});
  }
}

void WorldCamera::fill_face(cv::Rect* bounds) {
  const double near_m = params_.near_plane_m;
  clip_polygon(poly_cam_, clip_cam_, [near_m](const Eigen::Vector3d& q) { return q.x() - near_m; });
  if (clip_cam_.size() < 3) return;
  poly_px_.clear();
  for (const Eigen::Vector3d& q : clip_cam_) {
    const Eigen::Vector2d uv = model_.project(q);
    if (!uv.allFinite()) return;
    poly_px_.push_back(uv);
  }
  // Guard band: [-g, W + g] x [-g, H + g], one half-plane at a time.
  const double g = kGuardBandPx;
  const double w = width_px_;
  const double h = height_px_;
  clip_polygon(poly_px_, clip_px_, [g](const Eigen::Vector2d& q) { return q.x() + g; });
  clip_polygon(clip_px_, poly_px_, [g, w](const Eigen::Vector2d& q) { return w + g - q.x(); });
  clip_polygon(poly_px_, clip_px_, [g](const Eigen::Vector2d& q) { return q.y() + g; });
  clip_polygon(clip_px_, poly_px_, [g, h](const Eigen::Vector2d& q) { return h + g - q.y(); });
  if (poly_px_.size() < 3) return;

  // CameraModel puts the image centre at (W/2, H/2): pixel i spans [i, i + 1)
  // there, while OpenCV puts pixel i's centre at integer i, hence the -0.5.
  points_fixed_.clear();
  double u_min = w + g, u_max = -g, v_min = h + g, v_max = -g;
  for (const Eigen::Vector2d& q : poly_px_) {
    if (!q.allFinite()) return;
    u_min = std::min(u_min, q.x());
    u_max = std::max(u_max, q.x());
    v_min = std::min(v_min, q.y());
    v_max = std::max(v_max, q.y());
    points_fixed_.emplace_back(static_cast<int>(std::lround((q.x() - 0.5) * kShiftScale)),
                               static_cast<int>(std::lround((q.y() - 0.5) * kShiftScale)));
  }
  cv::fillConvexPoly(mask_, points_fixed_.data(), static_cast<int>(points_fixed_.size()), cv::Scalar(255),
                     cv::LINE_8, kShiftBits);
  const int x0 = static_cast<int>(std::floor(u_min));
  const int y0 = static_cast<int>(std::floor(v_min));
  const int x1 = static_cast<int>(std::ceil(u_max));
  const int y1 = static_cast<int>(std::ceil(v_max));
  const cv::Rect face = cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, width_px_, height_px_);
  if (face.empty()) return;
  *bounds = bounds->empty() ? face : (*bounds | face);
}

}  // namespace tgboa::world
