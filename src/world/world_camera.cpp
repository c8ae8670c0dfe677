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
// Natural style: texture sizes (texels; powers of two, so they tile).
constexpr int kGroundTexels = 512;
constexpr int kGroundLevels = 4;
constexpr int kCloudTexels = 256;
constexpr double kCloudTexelM = 8.0;
// The haze factor exp(-d / haze) is tabulated up to this many haze distances.
constexpr double kHazeTableSpan = 8.0;
constexpr int kHazeTableSize = 1024;
// Motion blur is capped at this smear.
constexpr int kMaxSmearPx = 64;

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

// A stateless 64-bit mix (splitmix64's finaliser): per-obstacle choices from
// (seed, index) without a generator to keep in step.
std::uint64_t mix64(std::uint64_t x) noexcept {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
double unit_from(std::uint64_t bits) noexcept { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

// Adds amplitude x smooth value noise of the given period (px) to out
// (CV_32F): a seeded grid of uniform values in [-1, 1], smoothstep-
// interpolated, wrapping at the edges (so a texture whose size is a multiple
// of the period tiles).
void add_value_noise(cv::Mat& out, int period_px, double amplitude, std::mt19937& rng) {
  const int gw = (out.cols + period_px - 1) / period_px;
  const int gh = (out.rows + period_px - 1) / period_px;
  std::vector<float> grid(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh));
  for (float& g : grid) g = static_cast<float>(2.0 * detail::uniform01(rng) - 1.0);
  auto at = [&](int gx, int gy) {
    return static_cast<double>(grid[static_cast<std::size_t>(gy % gh) * gw + static_cast<std::size_t>(gx % gw)]);
  };
  auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
  for (int y = 0; y < out.rows; ++y) {
    const int gy = y / period_px;
    const double ty = smooth(static_cast<double>(y % period_px) / period_px);
    auto* row = out.ptr<float>(y);
    for (int x = 0; x < out.cols; ++x) {
      const int gx = x / period_px;
      const double tx = smooth(static_cast<double>(x % period_px) / period_px);
      const double top = at(gx, gy) + (at(gx + 1, gy) - at(gx, gy)) * tx;
      const double bottom = at(gx, gy + 1) + (at(gx + 1, gy + 1) - at(gx, gy + 1)) * tx;
      row[x] += static_cast<float>(amplitude * (top + (bottom - top) * ty));
    }
  }
}

// floor() for the texel indices of the hot loops, where libm's is a call;
// |v| stays far below 2^62 (distances are capped before).
long long floor_ll(double v) noexcept {
  const auto i = static_cast<long long>(v);
  return i - static_cast<long long>(v < static_cast<double>(i));
}

// Scales a texture to zero mean and at most 1 in magnitude.
void normalise_texture(cv::Mat& t) {
  const cv::Scalar mean = cv::mean(t);
  t -= mean[0];
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(t, &lo, &hi);
  const double peak = std::max(std::abs(lo), std::abs(hi));
  if (peak > 0.0) t *= 1.0 / peak;
}

// Light reaching a surface of unit normal n: the ambient share from the whole
// sky plus the direct share from the sun (Lambert), 1 at most.
float lambert(const Eigen::Vector3d& n, const Eigen::Vector3d& sun, double ambient) noexcept {
  return static_cast<float>(ambient + (1.0 - ambient) * std::max(0.0, n.dot(sun)));
}
}  // namespace

void RenderParams::validate() const {
  if (!(near_plane_m < sensing_range_m)) {
    throw core::ConfigError("render.near_plane_m", fmt::format("{} m must be below render.sensing_range_m = {} m",
                                                               core::format_number(near_plane_m),
                                                               core::format_number(sensing_range_m)));
  }
  if (style == RenderStyle::kFlat && object_level <= background_level) {
    throw core::ConfigError("render.object_level",
                            fmt::format("{} must be above render.background_level = {}: the flat style draws "
                                        "objects as the bright class",
                                        object_level, background_level));
  }
  auto ordered = [](const char* min_key, double min, const char* max_key, double max) {
    if (min > max) {
      throw core::ConfigError(std::string("render.") + min_key,
                              fmt::format("{} must not be above render.{} = {}", core::format_number(min), max_key,
                                          core::format_number(max)));
    }
  };
  ordered("sun_elevation_min_deg", sun_elevation_min_deg, "sun_elevation_max_deg", sun_elevation_max_deg);
  ordered("obstacle_albedo_min_level", obstacle_albedo_min_level, "obstacle_albedo_max_level",
          obstacle_albedo_max_level);
}

WorldCamera::WorldCamera(const plan::CameraParams& camera, int width_px, int height_px, const RenderParams& params,
                         std::uint32_t seed)
    : model_(camera, width_px, height_px), width_px_(width_px), height_px_(height_px), params_(params), seed_(seed) {
  params_.validate();
  if (width_px < 16 || height_px < 16 || width_px > 16384 || height_px > 16384) {
    throw std::invalid_argument("world camera image must be between 16x16 and 16384x16384 pixels");
  }
  mask_.create(height_px, width_px, CV_8UC1);
  labels_.create(height_px, width_px, CV_16UC1);
  poly_cam_.reserve(2 * kSphereSides);
  clip_cam_.reserve(2 * kSphereSides);
  poly_px_.reserve(2 * kSphereSides);
  clip_px_.reserve(2 * kSphereSides);
  points_fixed_.reserve(2 * kSphereSides);
  if (params_.style == RenderStyle::kNatural) {
    build_natural();
    return;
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
}

void WorldCamera::build_natural() {
  // Its own stream of the seed, so adding a texture never moves the sun.
  std::mt19937 rng(seed_ ^ 0x6e61747572u);
  const double azimuth = detail::uniform(rng, 0.0, 2.0 * std::numbers::pi);
  const double elevation =
      detail::uniform(rng, params_.sun_elevation_min_deg, params_.sun_elevation_max_deg) * std::numbers::pi / 180.0;
  sun_world_ = {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};

  // Ground: octaves from patches of several metres down to single texels.
  cv::Mat ground(kGroundTexels, kGroundTexels, CV_32F, cv::Scalar(0));
  double amplitude = 1.0;
  for (int period = 128; period >= 2; period /= 2) {
    add_value_noise(ground, period, amplitude, rng);
    amplitude *= 0.6;
  }
  for (int y = 0; y < ground.rows; ++y) {
    auto* row = ground.ptr<float>(y);
    for (int x = 0; x < ground.cols; ++x) row[x] += static_cast<float>(amplitude * (2.0 * detail::uniform01(rng) - 1.0));
  }
  normalise_texture(ground);
  // Stored as bytes (code 128 + 127 v), so the finest level is a quarter
  // megabyte and stays in cache while rows of ground cross it in any
  // direction; ground_code_level_ turns a code into brightness.
  ground_mips_.clear();
  for (int level = 0; level < kGroundLevels; ++level) {
    cv::Mat codes;
    ground.convertTo(codes, CV_8U, 127.0, 128.0);
    ground_mips_.push_back(codes);
    cv::Mat half;
    if (level + 1 < kGroundLevels) cv::resize(ground, half, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    ground = half;
  }
  const double ground_light = lambert(Eigen::Vector3d::UnitZ(), sun_world_, params_.ambient);
  for (int code = 0; code < 256; ++code) {
    ground_code_level_[static_cast<std::size_t>(code)] = static_cast<float>(
        params_.ground_albedo_level * ground_light * (1.0 + params_.ground_texture_contrast * (code - 128) / 127.0));
  }

  // Clouds: density in [0, 1], thresholded at the quantile that leaves
  // cloud_cover of the layer covered.
  cloud_texture_.create(kCloudTexels, kCloudTexels, CV_32F);
  cloud_texture_.setTo(0);
  amplitude = 1.0;
  for (int period = 64; period >= 4; period /= 2) {
    add_value_noise(cloud_texture_, period, amplitude, rng);
    amplitude *= 0.5;
  }
  std::vector<float> values(cloud_texture_.begin<float>(), cloud_texture_.end<float>());
  const auto cut = static_cast<std::size_t>(
      std::clamp((1.0 - params_.cloud_cover) * static_cast<double>(values.size()), 0.0, values.size() - 1.0));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(cut), values.end());
  const float threshold = params_.cloud_cover <= 0.0 ? std::numeric_limits<float>::infinity() : values[cut];
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(cloud_texture_, &lo, &hi);
  const float soft = static_cast<float>(std::max(1e-6, 0.25 * (hi - static_cast<double>(threshold))));
  for (int y = 0; y < cloud_texture_.rows; ++y) {
    auto* row = cloud_texture_.ptr<float>(y);
    for (int x = 0; x < cloud_texture_.cols; ++x) row[x] = std::clamp((row[x] - threshold) / soft, 0.0f, 1.0f);
  }
  cloud_texture_.convertTo(cloud_texture_, CV_8U, 255.0);  // density x 255

  // Obstacles: one screen-space texture, each obstacle its own offset and
  // amplitude into it.
  obstacle_texture_.create(2 * height_px_, 2 * width_px_, CV_32F);
  obstacle_texture_.setTo(0);
  add_value_noise(obstacle_texture_, 24, 1.0, rng);
  add_value_noise(obstacle_texture_, 6, 0.5, rng);
  add_value_noise(obstacle_texture_, 2, 0.25, rng);
  normalise_texture(obstacle_texture_);

  // Vignetting: falls off with the squared distance from the centre.
  vignette_.create(height_px_, width_px_, CV_32F);
  const double cx = 0.5 * width_px_;
  const double cy = 0.5 * height_px_;
  const double r2_max = cx * cx + cy * cy;
  for (int y = 0; y < height_px_; ++y) {
    auto* row = vignette_.ptr<float>(y);
    for (int x = 0; x < width_px_; ++x) {
      const double dx = x + 0.5 - cx;
      const double dy = y + 0.5 - cy;
      row[x] = static_cast<float>(1.0 - params_.vignetting * (dx * dx + dy * dy) / r2_max);
    }
  }

  // Sensor noise: standard normal (Box-Muller), a seeded row offset per frame.
  std::mt19937 noise_rng(seed_ ^ 0x73656e73u);
  noise_bank_.create(2 * height_px_, width_px_, CV_32F);
  for (int y = 0; y < noise_bank_.rows; ++y) {
    auto* row = noise_bank_.ptr<float>(y);
    for (int x = 0; x < width_px_; x += 2) {
      const double u1 = 1.0 - detail::uniform01(noise_rng);  // (0, 1]
      const double u2 = detail::uniform01(noise_rng);
      const double r = std::sqrt(-2.0 * std::log(u1));
      row[x] = static_cast<float>(r * std::cos(2.0 * std::numbers::pi * u2));
      if (x + 1 < width_px_) row[x + 1] = static_cast<float>(r * std::sin(2.0 * std::numbers::pi * u2));
    }
  }

  radiance_.create(height_px_, width_px_, CV_32F);
  scratch_.create(height_px_, width_px_, CV_32F);
  sigma_.create(height_px_, width_px_, CV_32F);
}

Eigen::Matrix3d WorldCamera::camera_axes(const CameraPose& pose, CameraMount mount) noexcept {
  const Eigen::Vector3d& e = pose.euler_rad;
  if (mount == CameraMount::kGimbal) return Eigen::AngleAxisd(e.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return (Eigen::AngleAxisd(e.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(e.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(e.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

void WorldCamera::render(const World& world, const Eigen::Vector3d& p_world, double yaw_rad,
                         std::uint64_t frame_index, cv::Mat& out_gray) {
  CameraPose pose;
  pose.p_world_m = p_world;
  pose.euler_rad = {0.0, 0.0, yaw_rad};
  render_as(world, pose, CameraMount::kGimbal, frame_index, out_gray);
}

void WorldCamera::render(const World& world, const CameraPose& pose, std::uint64_t frame_index, cv::Mat& out_gray) {
  render_as(world, pose, params_.camera_mount, frame_index, out_gray);
}

void WorldCamera::render_as(const World& world, const CameraPose& pose, CameraMount mount, std::uint64_t frame_index,
                            cv::Mat& out_gray) {
  const bool finite = pose.p_world_m.allFinite() && pose.euler_rad.allFinite();
  if (params_.style == RenderStyle::kNatural) {
    // The background needs a place to look from; a non-finite pose shows the
    // sky and ground of a level camera at the origin's height of 1 m.
    const CameraPose safe =
        finite ? pose : CameraPose{Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    draw_background(safe.p_world_m, camera_axes(safe, mount));
    draw_obstacles(world, pose, mount, nullptr);
    expose(safe, mount, frame_index, out_gray);
    return;
  }
  draw_obstacles(world, pose, mount, nullptr);
  const auto rows = static_cast<std::uint64_t>(height_px_);
  const int background_row = static_cast<int>((frame_index * 7919u + seed_) % rows);
  const int object_row = static_cast<int>((frame_index * 104729u + seed_ * 31u + 17u) % rows);
  out_gray.create(height_px_, width_px_, CV_8UC1);
  background_bank_.rowRange(background_row, background_row + height_px_).copyTo(out_gray);
  object_bank_.rowRange(object_row, object_row + height_px_).copyTo(out_gray, mask_);
}

std::vector<ProjectedBox> WorldCamera::projected_boxes(const World& world, const Eigen::Vector3d& p_world,
                                                       double yaw_rad) {
  CameraPose pose;
  pose.p_world_m = p_world;
  pose.euler_rad = {0.0, 0.0, yaw_rad};
  return boxes_as(world, pose, CameraMount::kGimbal);
}

std::vector<ProjectedBox> WorldCamera::projected_boxes(const World& world, const CameraPose& pose) {
  return boxes_as(world, pose, params_.camera_mount);
}

std::vector<ProjectedBox> WorldCamera::boxes_as(const World& world, const CameraPose& pose, CameraMount mount) {
  std::vector<ProjectedBox> boxes;
  draw_obstacles(world, pose, mount, &boxes);
  std::sort(boxes.begin(), boxes.end(),
            [](const ProjectedBox& a, const ProjectedBox& b) { return a.obstacle_index < b.obstacle_index; });
  return boxes;
}

void WorldCamera::draw_background(const Eigen::Vector3d& p_world, const Eigen::Matrix3d& axes) {
  const RenderParams& r = params_;
  const double fx = model_.fx_px();
  const double fy = model_.fy_px();
  const double cx = model_.cx_px();
  const double cy = model_.cy_px();
  // A camera on or under the ground sees it at once below the horizon.
  const double height_m = std::max(1e-3, p_world.z());
  const float horizon = static_cast<float>(r.sky_horizon_level);
  const float zenith = static_cast<float>(r.sky_zenith_level);
  const float cloud = static_cast<float>(r.cloud_level);
  std::array<float, kHazeTableSize + 1> haze{};
  for (int i = 0; i <= kHazeTableSize; ++i) {
    haze[static_cast<std::size_t>(i)] = static_cast<float>(std::exp(-kHazeTableSpan * i / kHazeTableSize));
  }
  const double texel_m = r.ground_texture_m;
  const Eigen::Vector3d col_step = -axes.col(1) / fx;  // d(ray)/du
  const Eigen::Vector3d row_step = -axes.col(2) / fy;  // d(ray)/dv

  // The texel footprint grows with distance and grazing: the level whose
  // texels are about a pixel wide there, so the far ground averages instead
  // of aliasing.
  auto ground_level_for = [&](double distance_m, double sin_depression) {
    const double footprint_texels = distance_m / (fx * std::max(sin_depression, 1e-3) * texel_m);
    int level = 0;
    while (level + 1 < kGroundLevels && footprint_texels > static_cast<double>(2 << level)) ++level;
    return level;
  };
  auto haze_keep = [&](double distance_m) {
    const double at = std::min(distance_m / r.haze_distance_m, kHazeTableSpan) * (kHazeTableSize / kHazeTableSpan);
    const auto i = std::min(static_cast<int>(at), kHazeTableSize - 1);
    const auto f = static_cast<float>(at - i);
    return haze[static_cast<std::size_t>(i)] + f * (haze[static_cast<std::size_t>(i) + 1] - haze[static_cast<std::size_t>(i)]);
  };
  // Power-of-two texture sizes: the mask is the (non-negative) modulo.
  auto ground_at = [&](double gx, double gy, int level) {
    const cv::Mat& tex = ground_mips_[static_cast<std::size_t>(level)];
    const double inv_scale = 1.0 / (texel_m * (1 << level));
    const long long wrap = tex.cols - 1;
    const auto ix = static_cast<int>(floor_ll(gx * inv_scale) & wrap);
    const auto iy = static_cast<int>(floor_ll(gy * inv_scale) & wrap);
    return ground_code_level_[tex.ptr<std::uint8_t>(iy)[ix]];
  };
  // Sky: brightest at the horizon, a square-root ramp to the zenith.
  auto sky_at = [&](double sin_elevation) {
    return horizon + (zenith - horizon) * static_cast<float>(std::sqrt(std::max(0.0, sin_elevation)));
  };
  // Clouds thin out towards the horizon, where the layer is far.
  auto cloud_at = [&](float sky, double cx_m, double cy_m, double sin_elevation) {
    constexpr long long kWrap = kCloudTexels - 1;
    const auto ix = static_cast<int>(floor_ll(cx_m * (1.0 / kCloudTexelM)) & kWrap);
    const auto iy = static_cast<int>(floor_ll(cy_m * (1.0 / kCloudTexelM)) & kWrap);
    const float density = static_cast<float>(cloud_texture_.ptr<std::uint8_t>(iy)[ix]) *
                          static_cast<float>(std::min(1.0, sin_elevation / 0.08) / 255.0);
    return sky + (cloud - sky) * density;
  };
  const bool clouds = r.cloud_cover > 0.0 && p_world.z() < r.cloud_height_m;
  const double hazed_away_m = kHazeTableSpan * r.haze_distance_m;  // also keeps texel indices small

  for (int y = 0; y < height_px_; ++y) {
    auto* out = radiance_.ptr<float>(y);
    const Eigen::Vector3d d0 = axes.col(0) + (0.5 - cx) * col_step + (y + 0.5 - cy) * row_step;
    if (std::abs(col_step.z()) < 1e-12) {
      // No roll: the ray's height is the same along the row, and so are the
      // ground distance, the sky's elevation and the cloud layer's distance;
      // the hit points move linearly with x. Haze, mip level and sky
      // gradient are taken at the row's middle.
      const Eigen::Vector3d dm = d0 + (0.5 * width_px_) * col_step;
      const double sin_elevation = dm.z() / dm.norm();
      if (dm.z() < 0.0) {
        const double t = height_m / -dm.z();
        const double distance_m = t * dm.norm();
        if (distance_m > hazed_away_m) {
          std::fill(out, out + width_px_, horizon);
          continue;
        }
        const int level = ground_level_for(distance_m, -sin_elevation);
        const float keep = haze_keep(distance_m);
        const float haze_part = horizon * (1.0f - keep);
        double gx = p_world.x() + t * d0.x();
        double gy = p_world.y() + t * d0.y();
        const double step_x = t * col_step.x();
        const double step_y = t * col_step.y();
        for (int x = 0; x < width_px_; ++x, gx += step_x, gy += step_y) {
          out[x] = ground_at(gx, gy, level) * keep + haze_part;
        }
        continue;
      }
      const float sky = sky_at(sin_elevation);
      if (!clouds || sin_elevation <= 1e-4) {
        std::fill(out, out + width_px_, sky);
        continue;
      }
      const double t = (r.cloud_height_m - p_world.z()) / dm.z();
      double gx = p_world.x() + t * d0.x();
      double gy = p_world.y() + t * d0.y();
      const double step_x = t * col_step.x();
      const double step_y = t * col_step.y();
      for (int x = 0; x < width_px_; ++x, gx += step_x, gy += step_y) out[x] = cloud_at(sky, gx, gy, sin_elevation);
      continue;
    }
    // A rolled camera: the horizon crosses rows, every pixel on its own.
    Eigen::Vector3d d = d0;
    for (int x = 0; x < width_px_; ++x, d += col_step) {
      const double norm = d.norm();
      const double sin_elevation = d.z() / norm;
      if (sin_elevation < 0.0) {
        const double t = height_m / -d.z();
        const double distance_m = t * norm;
        if (distance_m > hazed_away_m) {
          out[x] = horizon;
          continue;
        }
        const float keep = haze_keep(distance_m);
        out[x] = ground_at(p_world.x() + t * d.x(), p_world.y() + t * d.y(), ground_level_for(distance_m, -sin_elevation)) *
                     keep +
                 horizon * (1.0f - keep);
        continue;
      }
      const float sky = sky_at(sin_elevation);
      if (!clouds || sin_elevation <= 1e-4) {
        out[x] = sky;
        continue;
      }
      const double t = (r.cloud_height_m - p_world.z()) / d.z();
      out[x] = cloud_at(sky, p_world.x() + t * d.x(), p_world.y() + t * d.y(), sin_elevation);
    }
  }
}

void WorldCamera::draw_obstacles(const World& world, const CameraPose& pose, CameraMount mount,
                                 std::vector<ProjectedBox>* boxes) {
  mask_.setTo(0);
  labels_.setTo(0);
  const Eigen::Vector3d& p_world = pose.p_world_m;
  if (!p_world.allFinite() || !pose.euler_rad.allFinite()) return;
  const bool natural = params_.style == RenderStyle::kNatural;
  const bool level = mount == CameraMount::kGimbal;
  const double c = std::cos(pose.euler_rad.z());
  const double s = std::sin(pose.euler_rad.z());
  const Eigen::Matrix3d axes = camera_axes(pose, mount);
  const Eigen::Matrix3d to_camera = axes.transpose();
  // World -> camera frame: translate to the camera, then undo the rotation.
  // The level camera keeps its two-term form (the flat renders of earlier
  // releases, pixel for pixel).
  auto to_cam = [&](const Eigen::Vector3d& q_world) -> Eigen::Vector3d {
    const Eigen::Vector3d d = q_world - p_world;
    if (level) return {c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z()};
    return to_camera * d;
  };
  const cv::Rect image(0, 0, width_px_, height_px_);

  // Farthest first, so a nearer obstacle paints over a farther one.
  order_.clear();
  for (std::size_t index = 0; index < world.obstacles.size(); ++index) {
    const double distance_m = world.obstacles[index].signed_distance_m(p_world);
    if (!(distance_m <= params_.sensing_range_m)) continue;  // also skips NaN
    order_.emplace_back(distance_m, index);
  }
  std::sort(order_.begin(), order_.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  if (natural && texture_contrast_.size() < world.obstacles.size() + 1) {
    texture_contrast_.resize(world.obstacles.size() + 1, 0.0f);
    texture_offset_.resize(world.obstacles.size() + 1);
  }

  cv::Rect drawn;  // the union of what was drawn, where the textures go
  for (const auto& [distance_m, index] : order_) {
    const Obstacle& o = world.obstacles[index];
    const auto label = static_cast<std::uint16_t>(std::min<std::size_t>(index + 1, 0xffff));
    // This obstacle's look, the same in every frame of this seed.
    const std::uint64_t h = mix64((static_cast<std::uint64_t>(seed_) << 32) ^ index);
    const auto albedo = static_cast<float>(params_.obstacle_albedo_min_level +
                                           (params_.obstacle_albedo_max_level - params_.obstacle_albedo_min_level) *
                                               unit_from(h));
    if (natural) {
      const std::uint64_t h2 = mix64(h);
      texture_contrast_[label] = static_cast<float>(params_.obstacle_texture_contrast_max * unit_from(h2));
      texture_offset_[label] = cv::Point(static_cast<int>(mix64(h2) % static_cast<std::uint64_t>(width_px_)),
                                         static_cast<int>(mix64(h2 + 1) % static_cast<std::uint64_t>(height_px_)));
    }
    auto paint = [&](const Eigen::Vector3d& normal_world) {
      return FacePaint{label, natural ? albedo * lambert(normal_world, sun_world_, params_.ambient) : 0.0f};
    };
    cv::Rect bounds;
    bool inside = distance_m < 0.0;
    switch (o.shape) {
      case Obstacle::Shape::kBox: {
        // Only faces turned towards the camera: for a convex solid they cover the silhouette.
        const Eigen::Vector3d& he = o.half_extents_m;
        for (int axis = 0; axis < 3 && !inside; ++axis) {
          for (const double sign : {-1.0, 1.0}) {
            if (!(sign * (p_world[axis] - o.center_m[axis]) > he[axis])) continue;
            const int a1 = (axis + 1) % 3;
            const int a2 = (axis + 2) % 3;
            poly_cam_.clear();
            constexpr std::array<std::pair<double, double>, 4> kCorners{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};
            for (const auto& [s1, s2] : kCorners) {
              Eigen::Vector3d q = o.center_m;
              q[axis] += sign * he[axis];
              q[a1] += s1 * he[a1];
              q[a2] += s2 * he[a2];
              poly_cam_.push_back(to_cam(q));
            }
            Eigen::Vector3d normal = Eigen::Vector3d::Zero();
            normal[axis] = sign;
            fill_face(&bounds, paint(normal));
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
          fill_face(&bounds, paint(Eigen::Vector3d(std::cos(t), std::sin(t), 0.0)));
        }
        const bool above = p_world.z() > o.height_m;
        const bool below = p_world.z() < 0.0;
        // Between the cylinder and the prism's corners: inside what is drawn.
        if (!any_side && !above && !below) inside = true;
        if ((above || below) && !inside) {
          poly_cam_.clear();
          for (int k = 0; k < kPoleSides; ++k) poly_cam_.push_back(to_cam(corner(k, above ? o.height_m : 0.0)));
          fill_face(&bounds, paint(Eigen::Vector3d(0.0, 0.0, above ? 1.0 : -1.0)));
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
        fill_face(&bounds, FacePaint{label, 0.0f});
        if (natural && !bounds.empty()) shade_sphere(o, label, bounds, p_world, axes, albedo);
        break;
      }
    }
    if (inside) {
      mask_.setTo(255);
      labels_.setTo(label);
      if (natural) radiance_.setTo(albedo * static_cast<float>(params_.ambient));
      bounds = image;
    }
    if (boxes != nullptr && !bounds.empty()) boxes->push_back({index, bounds});
    drawn = drawn.empty() ? bounds : (bounds.empty() ? drawn : (drawn | bounds));
  }

  if (natural && !drawn.empty()) {
    // Each obstacle's texture, in screen space (it does not follow the
    // surface as the view moves; per frame it is what a texture looks like).
    for (int y = drawn.y; y < drawn.y + drawn.height; ++y) {
      const auto* lab = labels_.ptr<std::uint16_t>(y);
      auto* rad = radiance_.ptr<float>(y);
      for (int x = drawn.x; x < drawn.x + drawn.width; ++x) {
        const std::uint16_t l = lab[x];
        if (l == 0) continue;
        const cv::Point& off = texture_offset_[l];
        rad[x] *= 1.0f + texture_contrast_[l] * obstacle_texture_.at<float>(y + off.y, x + off.x);
      }
    }
  }
}

void WorldCamera::shade_sphere(const Obstacle& o, std::uint16_t label, const cv::Rect& bounds,
                               const Eigen::Vector3d& p_world, const Eigen::Matrix3d& axes, float albedo) {
  const double fx = model_.fx_px();
  const double fy = model_.fy_px();
  const Eigen::Vector3d oc = p_world - o.center_m;
  const double cc = oc.squaredNorm() - o.radius_m * o.radius_m;
  for (int y = bounds.y; y < bounds.y + bounds.height; ++y) {
    const auto* lab = labels_.ptr<std::uint16_t>(y);
    auto* rad = radiance_.ptr<float>(y);
    for (int x = bounds.x; x < bounds.x + bounds.width; ++x) {
      if (lab[x] != label) continue;
      const Eigen::Vector3d d =
          axes * Eigen::Vector3d(1.0, -(x + 0.5 - model_.cx_px()) / fx, -(y + 0.5 - model_.cy_px()) / fy);
      const double a = d.squaredNorm();
      const double b = oc.dot(d);
      const double disc = b * b - a * cc;
      // Pixels of the circumscribing polygon that miss the sphere take the
      // normal at the ray's closest approach: the limb, grazing.
      const double t = disc >= 0.0 ? (-b - std::sqrt(disc)) / a : -b / a;
      const Eigen::Vector3d normal = (oc + t * d).normalized();
      rad[x] = albedo * lambert(normal, sun_world_, params_.ambient);
    }
  }
}

void WorldCamera::expose(const CameraPose& pose, CameraMount mount, std::uint64_t frame_index, cv::Mat& out_gray) {
  const RenderParams& r = params_;
  const int w = width_px_;
  const int h = height_px_;

  // Motion blur: the view turns by rate x exposure during the exposure; yaw
  // (about the camera's up axis) smears rows, pitch (about its left axis)
  // smears columns, as a box of that many pixels (edges replicated).
  if (r.motion_blur_exposure_ms > 0.0) {
    const double exposure_s = r.motion_blur_exposure_ms * 1e-3;
    const int along_rows = std::min(
        kMaxSmearPx, static_cast<int>(std::lround(std::abs(pose.rates_rad_s.z()) * exposure_s * model_.fx_px())));
    const double pitch_rate = mount == CameraMount::kGimbal ? 0.0 : pose.rates_rad_s.y();
    const int along_cols =
        std::min(kMaxSmearPx, static_cast<int>(std::lround(std::abs(pitch_rate) * exposure_s * model_.fy_px())));
    if (along_rows >= 2 || along_cols >= 2) {
      cv::blur(radiance_, radiance_, cv::Size(std::max(1, along_rows), std::max(1, along_cols)), cv::Point(-1, -1),
               cv::BORDER_REPLICATE);
    }
  }
  if (r.blur_sigma_px > 0.0) {
    cv::GaussianBlur(radiance_, radiance_, cv::Size(0, 0), r.blur_sigma_px, r.blur_sigma_px, cv::BORDER_REPLICATE);
  }

  // Auto-exposure: a first frame is exposed right; later frames close
  // exposure_adapt of the remaining error each, as a camera's loop does.
  if (r.auto_exposure) {
    double sum = 0.0;
    long long count = 0;
    for (int y = 0; y < h; y += 4) {
      const auto* row = radiance_.ptr<float>(y);
      for (int x = 0; x < w; x += 4, ++count) sum += static_cast<double>(row[x] * vignette_.at<float>(y, x));
    }
    const double mean = sum / static_cast<double>(std::max(1LL, count));
    const double wanted = std::clamp(r.exposure_target_level / std::max(mean, 1e-3), 1.0 / 16.0, 16.0);
    exposure_ = exposure_started_ ? exposure_ + r.exposure_adapt * (wanted - exposure_) : wanted;
    exposure_started_ = true;
  } else {
    exposure_ = 1.0;
  }

  // The signal, then read and shot noise: sigma^2 = read^2 + gain x signal.
  const int noise_row = static_cast<int>((frame_index * 7919u + seed_) % static_cast<std::uint64_t>(h));
  cv::multiply(radiance_, vignette_, scratch_, exposure_);
  cv::max(scratch_, 0.0, scratch_);
  scratch_.convertTo(sigma_, CV_32F, r.shot_noise_gain, r.read_noise_level * r.read_noise_level);
  cv::sqrt(sigma_, sigma_);
  cv::multiply(sigma_, noise_bank_.rowRange(noise_row, noise_row + h), sigma_);
  cv::add(scratch_, sigma_, scratch_);
  scratch_.convertTo(out_gray, CV_8U);  // rounds and saturates to [0, 255]
}

void WorldCamera::fill_face(cv::Rect* bounds, const FacePaint& paint) {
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
  const int n_points = static_cast<int>(points_fixed_.size());
  cv::fillConvexPoly(mask_, points_fixed_.data(), n_points, cv::Scalar(255), cv::LINE_8, kShiftBits);
  cv::fillConvexPoly(labels_, points_fixed_.data(), n_points, cv::Scalar(paint.label), cv::LINE_8, kShiftBits);
  if (params_.style == RenderStyle::kNatural) {
    cv::fillConvexPoly(radiance_, points_fixed_.data(), n_points, cv::Scalar(paint.radiance), cv::LINE_8, kShiftBits);
  }
  const int x0 = static_cast<int>(std::floor(u_min));
  const int y0 = static_cast<int>(std::floor(v_min));
  const int x1 = static_cast<int>(std::ceil(u_max));
  const int y1 = static_cast<int>(std::ceil(v_max));
  const cv::Rect face = cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, width_px_, height_px_);
  if (face.empty()) return;
  *bounds = bounds->empty() ? face : (*bounds | face);
}

}  // namespace tgboa::world
