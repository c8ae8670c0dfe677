// The natural style of the world camera, each part of its model checked
// alone against what the model says it must give: the horizon where the
// pinhole model puts it for each mount, Lambert shading from the seeded sun,
// the sensor's noise, vignetting and auto-exposure, motion blur, and the
// truth masks (the same silhouettes as the flat style, nearest obstacle on
// top).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "tgboa/core/config_error.hpp"
#include "tgboa/plan/camera_model.hpp"
#include "tgboa/vision/otsu.hpp"
#include "tgboa/world/world_camera.hpp"
#include "tgboa/world/world_generator.hpp"

// Its own namespace: world_camera_test.cpp, in the same binary, has helpers of the same names.
namespace tgboa::world::natural_render {
namespace {

constexpr int kW = 640;
constexpr int kH = 480;

// A natural camera with the sensor switched off: the picture is the scene's
// radiance, rounded.
RenderParams clean_natural() {
  RenderParams r;
  r.style = RenderStyle::kNatural;
  r.cloud_cover = 0.0;
  r.blur_sigma_px = 0.0;
  r.vignetting = 0.0;
  r.auto_exposure = false;
  r.read_noise_level = 0.0;
  r.shot_noise_gain = 0.0;
  r.haze_distance_m = 1e6;
  r.ground_texture_contrast = 0.0;
  r.obstacle_texture_contrast_max = 0.0;
  return r;
}

cv::Mat render(const RenderParams& r, const World& w, const CameraPose& pose, std::uint32_t seed = 1,
               std::uint64_t frame = 0) {
  WorldCamera camera(plan::CameraParams{}, kW, kH, r, seed);
  cv::Mat image;
  camera.render(w, pose, frame, image);
  return image;
}

World with(std::initializer_list<Obstacle> obstacles) {
  World w;
  w.obstacles = obstacles;
  return w;
}

CameraPose at(double x, double y, double z, double roll = 0, double pitch = 0, double yaw = 0) {
  CameraPose p;
  p.p_world_m = {x, y, z};
  p.euler_rad = {roll, pitch, yaw};
  return p;
}

double row_mean(const cv::Mat& img, int y, int x0 = 0, int x1 = kW) {
  return cv::mean(img(cv::Rect(x0, y, x1 - x0, 1)))[0];
}

// Sky bright, ground dark and flat: the horizon is where the level changes.
RenderParams horizon_params() {
  RenderParams r = clean_natural();
  r.sky_zenith_level = 220;
  r.sky_horizon_level = 220;
  r.ground_albedo_level = 60;
  r.ambient = 1.0;
  return r;
}

TEST(NaturalRender, LevelCameraSeesTheHorizonOnTheMiddleRowAtAnyHeight) {
  const plan::CameraParams cam;
  for (const double z : {0.5, 1.5, 20.0}) {
    const cv::Mat img = render(horizon_params(), World{}, at(0, 0, z));
    EXPECT_NEAR(row_mean(img, kH / 2 - 1), 220, 0.5) << "z " << z;
    // The middle row looks half a pixel down: ground 2 fy z away, hazed a little.
    const double keep = std::exp(-2.0 * cam.fy_px * z / horizon_params().haze_distance_m);
    EXPECT_NEAR(row_mean(img, kH / 2), 60 * keep + 220 * (1 - keep), 0.6) << "z " << z;
  }
}

TEST(NaturalRender, GimbalStaysLevelWhileABodyMountedCameraPitchesAndRolls) {
  const plan::CameraParams cam;
  const double pitch = 0.1;  // nose down: the horizon rises in the image
  RenderParams gimbal = horizon_params();
  const cv::Mat g = render(gimbal, World{}, at(0, 0, 1.5, 0.2, pitch, 0.3));
  EXPECT_NEAR(row_mean(g, kH / 2 - 1), 220, 0.5);
  EXPECT_NEAR(row_mean(g, kH / 2), 60, 0.5);

  RenderParams body = horizon_params();
  body.camera_mount = CameraMount::kBody;
  const cv::Mat b = render(body, World{}, at(0, 0, 1.5, 0, pitch, 0.3));
  const double horizon_v = kH / 2.0 - cam.fy_px * std::tan(pitch);
  EXPECT_NEAR(row_mean(b, static_cast<int>(horizon_v) - 2), 220, 0.5);
  EXPECT_NEAR(row_mean(b, static_cast<int>(horizon_v) + 2), 60, 0.5);

  // Rolled right wing down (positive roll about the forward axis): the
  // camera's right looks lower, so just above the middle row the left is
  // still sky and the right already ground.
  const cv::Mat r = render(body, World{}, at(0, 0, 1.5, 0.2, 0, 0));
  EXPECT_NEAR(row_mean(r, kH / 2 - 20, 0, 40), 220, 0.5);
  EXPECT_NEAR(row_mean(r, kH / 2 - 20, kW - 40, kW), 60, 0.5);
}

// The binarizer's horizon for a body-fixed camera (vision.horizon:
// attitude) is where this renderer draws it: every pixel more than 1.5 px
// from the line is sky (220) on its sky side and ground (60) on the other.
TEST(NaturalRender, TheVisionsHorizonForABodyCameraIsWhereItIsDrawn) {
  RenderParams body = horizon_params();
  body.camera_mount = CameraMount::kBody;
  const plan::CameraParams cam;
  vision::VisionParams vp;
  vp.horizon = vision::Horizon::kAttitude;
  const vision::Binarizer binarizer(vp, plan::horizon_camera(cam));
  const std::vector<std::pair<double, double>> attitudes = {{0.2, 0.1}, {-0.35, -0.15}, {0.6, 0.05}, {-0.05, 0.25}};
  for (const auto& [roll, pitch] : attitudes) {
    const cv::Mat img = render(body, World{}, at(0, 0, 1.5, roll, pitch, 0.7));
    const vision::HorizonLine line = binarizer.horizon_line(kW, kH, vision::CameraAttitude{roll, pitch});
    const double px_per_up = 1.0 / std::hypot(line.up_per_x, line.up_per_y);
    int checked = 0;
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const double up = line.up0 + line.up_per_x * (x + 0.5) + line.up_per_y * (y + 0.5);
        if (std::abs(up) * px_per_up < 1.5) continue;
        const int level = img.at<std::uint8_t>(y, x);
        ASSERT_EQ(level, up > 0 ? 220 : 60) << "roll " << roll << " pitch " << pitch << " pixel " << x << "," << y;
        ++checked;
      }
    }
    EXPECT_GT(checked, kW * kH * 9 / 10);
  }
}

TEST(NaturalRender, ShadingIsLambertFromTheSeededSunAndObstaclesKeepTheirAlbedo) {
  RenderParams r = clean_natural();
  r.obstacle_albedo_min_level = 180;
  r.obstacle_albedo_max_level = 180;
  r.ambient = 0.25;
  const World w = with({Obstacle::box({6, 0, 1.5}, {1, 2, 2})});
  for (const std::uint32_t seed : {1u, 2u, 3u, 4u}) {
    WorldCamera camera(plan::CameraParams{}, kW, kH, r, seed);
    cv::Mat img;
    camera.render(w, at(0, 0, 1.5), 0, img);
    // The face towards the camera has normal -x.
    const Eigen::Vector3d& sun = camera.sun_direction();
    EXPECT_NEAR(sun.norm(), 1.0, 1e-12);
    const double expected = 180.0 * (0.25 + 0.75 * std::max(0.0, -sun.x()));
    EXPECT_NEAR(img.at<std::uint8_t>(kH / 2, kW / 2), expected, 0.51) << "seed " << seed;
  }
}

TEST(NaturalRender, TheSunAndAlbedosAreDrawnFromTheirRangesAndVaryAcrossObstacles) {
  RenderParams r = clean_natural();
  r.ambient = 1.0;  // brightness = albedo
  r.sun_elevation_min_deg = 30;
  r.sun_elevation_max_deg = 40;
  World w;
  for (const double y : {-2.0, -1.0, 0.0, 1.0, 2.0}) {
    for (const double z : {0.6, 1.5, 2.4}) w.obstacles.push_back(Obstacle::box({8, y, z}, {0.5, 0.5, 0.5}));
  }
  WorldCamera camera(plan::CameraParams{}, kW, kH, r, 7);
  cv::Mat img;
  camera.render(w, at(0, 0, 1.5), 0, img);
  const double elevation_deg = std::asin(camera.sun_direction().z()) * 180.0 / std::numbers::pi;
  EXPECT_GE(elevation_deg, 30.0 - 1e-9);
  EXPECT_LE(elevation_deg, 40.0 + 1e-9);
  double lo = 1e9, hi = -1e9;
  for (const ProjectedBox& b : camera.projected_boxes(w, at(0, 0, 1.5))) {
    const cv::Point c(b.box_px.x + b.box_px.width / 2, b.box_px.y + b.box_px.height / 2);
    const double level = img.at<std::uint8_t>(c);
    EXPECT_GE(level, r.obstacle_albedo_min_level - 0.5);
    EXPECT_LE(level, r.obstacle_albedo_max_level + 0.5);
    lo = std::min(lo, level);
    hi = std::max(hi, level);
  }
  // Fifteen draws from [40, 240]: some darker than the ground, some brighter than the sky's zenith.
  EXPECT_LT(lo, r.ground_albedo_level);
  EXPECT_GT(hi, r.sky_zenith_level);
}

TEST(NaturalRender, SensorNoiseHasTheModelsSigmaAtEveryLevel) {
  for (const double level : {30.0, 120.0, 200.0}) {
    RenderParams r = clean_natural();
    r.sky_zenith_level = level;
    r.sky_horizon_level = level;
    r.read_noise_level = 2.0;
    r.shot_noise_gain = 0.1;
    const cv::Mat img = render(r, World{}, at(0, 0, 1.5, 0, 0, 0));
    cv::Scalar mean, sd;
    cv::meanStdDev(img(cv::Rect(0, 0, kW, kH / 2 - 1)), mean, sd);  // the sky
    const double sigma = std::sqrt(4.0 + 0.1 * level);
    EXPECT_NEAR(mean[0], level, 0.2) << level;
    // Quantisation adds 1/12 of a level's variance.
    EXPECT_NEAR(sd[0], std::sqrt(sigma * sigma + 1.0 / 12.0), 0.05 * sigma) << level;
  }
}

TEST(NaturalRender, VignettingDarkensTheCornersByItsShare) {
  RenderParams r = clean_natural();
  r.sky_zenith_level = 200;
  r.sky_horizon_level = 200;
  r.ground_albedo_level = 200;
  r.ambient = 1.0;
  r.vignetting = 0.3;
  const cv::Mat img = render(r, World{}, at(0, 0, 1.5));
  EXPECT_NEAR(img.at<std::uint8_t>(kH / 2, kW / 2), 200, 1.0);
  EXPECT_NEAR(img.at<std::uint8_t>(0, 0), 200 * 0.7, 1.5);
  EXPECT_NEAR(img.at<std::uint8_t>(kH - 1, kW - 1), 200 * 0.7, 1.5);
}

TEST(NaturalRender, AutoExposureBringsTheMeanToItsTargetAndFollowsAtItsRate) {
  RenderParams r = clean_natural();
  r.sky_zenith_level = 40;
  r.sky_horizon_level = 40;
  r.ground_albedo_level = 40;
  r.ambient = 1.0;
  r.auto_exposure = true;
  r.exposure_target_level = 128;
  r.exposure_adapt = 0.25;
  WorldCamera camera(plan::CameraParams{}, kW, kH, r, 1);
  cv::Mat img;
  camera.render(World{}, at(0, 0, 1.5), 0, img);
  EXPECT_NEAR(cv::mean(img)[0], 128, 1.0) << "the first frame is exposed right";
  EXPECT_NEAR(camera.exposure(), 128.0 / 40.0, 1e-3);
  // A wall filling the view, of brightness 160: the exposure it wants is
  // 128 / 160, and each frame closes a quarter of the remaining gap.
  r.obstacle_albedo_min_level = 160;
  r.obstacle_albedo_max_level = 160;
  WorldCamera walled(plan::CameraParams{}, kW, kH, r, 1);
  walled.render(World{}, at(0, 0, 1.5), 0, img);
  const World wall = with({Obstacle::box({3, 0, 1.5}, {1, 100, 100})});
  double exposure = walled.exposure();
  for (int k = 1; k <= 3; ++k) {
    walled.render(wall, at(0, 0, 1.5), static_cast<std::uint64_t>(k), img);
    exposure += 0.25 * (0.8 - exposure);
    EXPECT_NEAR(walled.exposure(), exposure, 1e-3) << "frame " << k;
  }
  for (int k = 4; k < 80; ++k) walled.render(wall, at(0, 0, 1.5), static_cast<std::uint64_t>(k), img);
  EXPECT_NEAR(cv::mean(img)[0], 128, 1.0) << "converged";
}

TEST(NaturalRender, YawRateSmearsRowsByRateTimesExposure) {
  RenderParams r = clean_natural();
  r.ambient = 1.0;
  r.obstacle_albedo_min_level = 250;
  r.obstacle_albedo_max_level = 250;
  r.sky_zenith_level = 20;
  r.sky_horizon_level = 20;
  r.motion_blur_exposure_ms = 10.0;
  const World w = with({Obstacle::box({6, 0, 1.5}, {1, 2, 2})});
  const int y = kH / 2 - 60;  // above the horizon, on the box
  auto edge_width = [&](double yaw_rate) {
    CameraPose pose = at(0, 0, 1.5);
    pose.rates_rad_s = {0, 0, yaw_rate};
    const cv::Mat img = render(r, w, pose);
    int partial = 0;
    for (int x = 0; x < kW; ++x) {
      const int v = img.at<std::uint8_t>(y, x);
      if (v > 25 && v < 245) ++partial;
    }
    return partial / 2;  // two edges
  };
  EXPECT_LE(edge_width(0.0), 1);
  // 2 rad/s x 10 ms x 1000 px/rad = 20 px of smear.
  EXPECT_NEAR(edge_width(2.0), 19, 2);
}

TEST(NaturalRender, TruthHasTheFlatSilhouettesAndTheNearestObstacleOnTop) {
  const World w = with({Obstacle::box({10, 0, 1.5}, {1, 4, 3}), Obstacle::box({6, 0.5, 1.5}, {1, 1, 1})});
  WorldCamera flat(plan::CameraParams{}, kW, kH, RenderParams{}, 1);
  RenderParams nr = clean_natural();
  WorldCamera natural(plan::CameraParams{}, kW, kH, nr, 1);
  cv::Mat a, b;
  flat.render(w, at(0, 0, 1.5), 0, a);
  natural.render(w, at(0, 0, 1.5), 0, b);
  EXPECT_EQ(cv::countNonZero(flat.truth_mask() != natural.truth_mask()), 0);
  EXPECT_GT(cv::countNonZero(natural.truth_mask()), 1000);
  // The near box (label 2) covers the image centre-left; the far one around it.
  const cv::Mat& labels = natural.truth_labels();
  ASSERT_EQ(labels.type(), CV_16UC1);
  EXPECT_EQ(labels.at<std::uint16_t>(kH / 2, kW / 2 + 80), 1);
  EXPECT_EQ(labels.at<std::uint16_t>(kH / 2, kW / 2 - 40), 2);
  EXPECT_EQ(labels.at<std::uint16_t>(5, 5), 0);
  EXPECT_EQ(cv::countNonZero((labels > 0) != natural.truth_mask()), 0);
}

TEST(NaturalRender, SameSeedSameFramesOtherSeedOtherFrames) {
  RenderParams r;
  r.style = RenderStyle::kNatural;
  const World w = generate_world(WorldGenParams{}, 3);
  WorldCamera a(plan::CameraParams{}, kW, kH, r, 11);
  WorldCamera b(plan::CameraParams{}, kW, kH, r, 11);
  WorldCamera c(plan::CameraParams{}, kW, kH, r, 12);
  cv::Mat fa, fb, fc;
  for (std::uint64_t k = 0; k < 4; ++k) {
    const CameraPose pose = at(w.start_m.x() + 0.5 * static_cast<double>(k), w.start_m.y(), w.start_m.z());
    a.render(w, pose, k, fa);
    b.render(w, pose, k, fb);
    c.render(w, pose, k, fc);
    EXPECT_EQ(cv::countNonZero(fa != fb), 0) << "frame " << k;
    EXPECT_GT(cv::countNonZero(fa != fc), kW * kH / 4) << "frame " << k;
  }
}

TEST(NaturalRender, NonFinitePoseShowsNoObstacle) {
  RenderParams r;
  r.style = RenderStyle::kNatural;
  const World w = with({Obstacle::box({6, 0, 1.5}, {1, 2, 2})});
  WorldCamera camera(plan::CameraParams{}, kW, kH, r, 1);
  cv::Mat img;
  camera.render(w, at(NAN, 0, 1.5), 0, img);
  EXPECT_EQ(img.size(), cv::Size(kW, kH));
  EXPECT_EQ(cv::countNonZero(camera.truth_mask()), 0);
}

TEST(NaturalRender, BadRangesAreRejectedNamingTheKeyAndFlatLevelsDoNotBindNatural) {
  RenderParams r;
  r.style = RenderStyle::kNatural;
  r.sun_elevation_min_deg = 50;
  r.sun_elevation_max_deg = 40;
  try {
    r.validate();
    ADD_FAILURE() << "reversed range accepted";
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("render.sun_elevation_min_deg"), std::string::npos) << e.what();
  }
  RenderParams n;
  n.style = RenderStyle::kNatural;
  n.object_level = 10;  // below background_level: only the flat style cares
  EXPECT_NO_THROW(n.validate());
  n.style = RenderStyle::kFlat;
  EXPECT_THROW(n.validate(), core::ConfigError);
}

}  // namespace
}  // namespace tgboa::world::natural_render
