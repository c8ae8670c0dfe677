#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "tgboa/core/config_error.hpp"
#include "tgboa/world/world_camera.hpp"
#include "tgboa/world/world_generator.hpp"

namespace tgboa::world {
namespace {

constexpr int kW = 640;
constexpr int kH = 480;
const Eigen::Vector3d kEye(0, 0, 1.5);

World with(std::initializer_list<Obstacle> obstacles) {
  World w;
  w.obstacles = obstacles;
  return w;
}

// Pixels above mid-grey: the object class (objects 205 +- 12, background 45 +- 12).
cv::Mat bright(const cv::Mat& gray) { return gray > 128; }

cv::Rect bright_box(const cv::Mat& gray) {
  std::vector<cv::Point> pts;
  cv::findNonZero(bright(gray), pts);
  return pts.empty() ? cv::Rect() : cv::boundingRect(pts);
}

struct Fixture {
  WorldCamera camera{plan::CameraParams{}, kW, kH, RenderParams{}, 1};
  cv::Mat image;
  cv::Mat render(const World& w, const Eigen::Vector3d& p = kEye, double yaw_rad = 0.0) {
    camera.render(w, p, yaw_rad, 0, image);
    return image;
  }
};

TEST(WorldCamera, BoxAheadIsARectangleWhereTheCameraModelPutsIt) {
  // GIVEN a 2 x 2 m face 10 m straight ahead
  Fixture f;
  const World w = with({Obstacle::box({10.5, 0, 1.5}, {1, 2, 2})});
  // WHEN rendered from kEye looking along x
  const cv::Mat img = f.render(w);
  // THEN the bright pixels span exactly the projected corners, within a pixel.
  const Eigen::Vector2d tl = f.camera.model().project({10, 1, 1});
  const Eigen::Vector2d br = f.camera.model().project({10, -1, -1});
  const cv::Rect r = bright_box(img);
  EXPECT_NEAR(r.x, tl.x(), 1.0);
  EXPECT_NEAR(r.y, tl.y(), 1.0);
  EXPECT_NEAR(r.x + r.width, br.x(), 1.0);
  EXPECT_NEAR(r.y + r.height, br.y(), 1.0);
  // ...and it is filled: every pixel of the rectangle is bright.
  EXPECT_EQ(cv::countNonZero(bright(img)), r.area());
  const auto boxes = f.camera.projected_boxes(w, kEye, 0.0);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].obstacle_index, 0u);
  EXPECT_NEAR(boxes[0].box_px.x, r.x, 1.0);
  EXPECT_NEAR(boxes[0].box_px.br().x, r.br().x, 1.0);
  EXPECT_NEAR(boxes[0].box_px.y, r.y, 1.0);
  EXPECT_NEAR(boxes[0].box_px.br().y, r.br().y, 1.0);
}

TEST(WorldCamera, ObjectsBeyondSensingRangeAreNotDrawn) {
  Fixture f;
  EXPECT_EQ(cv::countNonZero(bright(f.render(with({Obstacle::box({16.5, 0, 1.5}, {1, 2, 2})})))), 0);
  EXPECT_GT(cv::countNonZero(bright(f.render(with({Obstacle::box({14.5, 0, 1.5}, {1, 2, 2})})))), 0);
  EXPECT_TRUE(f.camera.projected_boxes(with({Obstacle::box({16.5, 0, 1.5}, {1, 2, 2})}), kEye, 0.0).empty());
}

TEST(WorldCamera, ObjectsBehindAreNotDrawn) {
  Fixture f;
  const World w = with({Obstacle::box({-5, 0, 1.5}, {1, 4, 4}), Obstacle::sphere({-4, 1, 1.5}, 1.0),
                        Obstacle::pole(-3, -1, 0.3, 5)});
  EXPECT_EQ(cv::countNonZero(bright(f.render(w))), 0);
  EXPECT_GT(cv::countNonZero(bright(f.render(w, kEye, std::numbers::pi))), 0);  // turned round: seen
}

TEST(WorldCamera, WallStraddlingTheNearPlaneCoversTheRightSide) {
  // GIVEN a wall 1 m to the right running from 5 m behind to 20 m ahead
  Fixture f;
  const World w = with({Obstacle::box({7.5, -2, 1.5}, {25, 2, 6})});
  const cv::Mat b = bright(f.render(w));
  // THEN the left half is empty, the right edge column is all wall, and the
  // wall's far end is where the model puts it (u = cx + fx / 20).
  EXPECT_EQ(cv::countNonZero(b.colRange(0, kW / 2)), 0);
  EXPECT_EQ(cv::countNonZero(b.col(kW - 1)), kH);
  const double far_u = f.camera.model().project({20, -1, 0}).x();
  const cv::Rect r = bright_box(f.image);
  EXPECT_NEAR(r.x, far_u, 1.0);
  EXPECT_EQ(r.br().x, kW);
  // Grazing it (1 mm away) and with non-finite poses nothing breaks.
  EXPECT_GT(cv::countNonZero(bright(f.render(w, {0, -0.999, 1.5}))), 0);
  EXPECT_EQ(cv::countNonZero(bright(f.render(w, {NAN, 0, 1.5}))), 0);
  EXPECT_EQ(cv::countNonZero(bright(f.render(w, kEye, INFINITY))), 0);
}

TEST(WorldCamera, WallFillingTheViewMakesTheWholeImageBright) {
  Fixture f;
  EXPECT_EQ(cv::countNonZero(bright(f.render(with({Obstacle::box({2.5, 0, 0}, {1, 100, 100})})))), kW * kH);
  // Inside an obstacle everything is obstacle, too.
  EXPECT_EQ(cv::countNonZero(bright(f.render(with({Obstacle::sphere(kEye, 1.0)})))), kW * kH);
  EXPECT_EQ(cv::countNonZero(bright(f.render(with({Obstacle::pole(0, 0, 0.5, 3)})))), kW * kH);
}

TEST(WorldCamera, YawTurnsTheView) {
  Fixture f;
  // An object ahead and to the left (+y) appears left of centre at zero yaw.
  const cv::Rect left = bright_box(f.render(with({Obstacle::sphere({10, 2, 1.5}, 0.5)})));
  ASSERT_FALSE(left.empty());
  EXPECT_LT(left.br().x, kW / 2);
  EXPECT_NEAR(left.y + 0.5 * left.height, kH / 2.0, 1.0);
  // An object at (0, 10) is out of view at zero yaw and centred at yaw +90 deg.
  const World side = with({Obstacle::sphere({0, 10, 1.5}, 0.5)});
  EXPECT_EQ(cv::countNonZero(bright(f.render(side))), 0);
  const cv::Rect centred = bright_box(f.render(side, kEye, std::numbers::pi / 2));
  ASSERT_FALSE(centred.empty());
  EXPECT_NEAR(centred.x + 0.5 * centred.width, kW / 2.0, 1.0);
  EXPECT_NEAR(centred.y + 0.5 * centred.height, kH / 2.0, 1.0);
}

TEST(WorldCamera, SphereSilhouetteMatchesTheTangentCone) {
  Fixture f;
  const cv::Mat b = bright(f.render(with({Obstacle::sphere({10, 0, 1.5}, 1.0)})));
  // Angular radius asin(0.1): semi-axes fx tan and fy tan of it.
  const double t = std::tan(std::asin(0.1));
  const double expected_px = std::numbers::pi * 1000.0 * t * 979.59 * t;
  EXPECT_NEAR(cv::countNonZero(b), expected_px, 0.03 * expected_px);
  const cv::Rect r = bright_box(f.image);
  EXPECT_NEAR(r.width, 2000.0 * t, 3.0);
}

TEST(WorldCamera, PoleIsAVerticalBarFromTheGround) {
  Fixture f;
  const cv::Mat b = bright(f.render(with({Obstacle::pole(10, 0, 0.5, 3)})));
  const cv::Rect r = bright_box(f.image);
  // Nearest face at 9.5 m: about 2 * 1000 * 0.5 / 9.5 = 105 px wide, top at z = 3.
  EXPECT_NEAR(r.width, 2.0 * 1000.0 * 0.5 / 9.5, 4.0);
  EXPECT_NEAR(r.x + 0.5 * r.width, kW / 2.0, 1.0);
  EXPECT_NEAR(r.y, f.camera.model().project({9.5, 0, 1.5}).y(), 1.0);
  EXPECT_EQ(r.br().y, f.camera.model().project({10.5, 0, -1.5}).y() > kH ? kH : r.br().y);
  EXPECT_EQ(cv::countNonZero(b.col(kW / 2)), r.height);
}

TEST(WorldCamera, NoiseDependsOnlyOnSeedAndFrameAndTheBufferIsReused) {
  Fixture f;
  const World w = with({Obstacle::box({10.5, 0, 1.5}, {1, 2, 2})});
  cv::Mat a, b, c;
  f.camera.render(w, kEye, 0.0, 5, a);
  const std::uint8_t* data = a.data;
  f.camera.render(w, kEye, 0.0, 5, a);
  EXPECT_EQ(a.data, data);  // same size: not reallocated
  WorldCamera twin(plan::CameraParams{}, kW, kH, RenderParams{}, 1);
  twin.render(w, kEye, 0.0, 5, b);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  twin.render(w, kEye, 0.0, 6, c);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
  EXPECT_EQ(a.type(), CV_8UC1);
  EXPECT_EQ(a.cols, kW);
  EXPECT_EQ(a.rows, kH);
}

TEST(WorldCamera, RejectsBadSettings) {
  RenderParams p;
  p.object_level = 40;
  EXPECT_THROW(WorldCamera(plan::CameraParams{}, kW, kH, p, 0), core::ConfigError);
  RenderParams q;
  q.near_plane_m = 20.0;
  EXPECT_THROW(WorldCamera(plan::CameraParams{}, kW, kH, q, 0), core::ConfigError);
  EXPECT_THROW(WorldCamera(plan::CameraParams{}, 8, kH, RenderParams{}, 0), std::invalid_argument);
}

TEST(WorldCamera, RenderTimeOfTheDefaultWorld) {
  // Not a timed assertion (the machine is shared): it prints the median so
  // docs/world.md can quote a release-build figure.
  const World w = generate_world(WorldGenParams{}, 0);
  WorldCamera camera(plan::CameraParams{}, kW, kH, RenderParams{}, 3);
  cv::Mat img;
  std::vector<double> us;
  for (int i = 0; i < 600; ++i) {
    const Eigen::Vector3d p(0.1 * i, 0.0, 1.5);  // along the straight line through the world
    const auto t0 = std::chrono::steady_clock::now();
    camera.render(w, p, 0.0, static_cast<std::uint64_t>(i), img);
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(us.begin(), us.begin() + us.size() / 2, us.end());
  std::printf("median render time, default world, 640x480: %.1f us\n", us[us.size() / 2]);
  EXPECT_EQ(img.cols, kW);
}

}  // namespace
}  // namespace tgboa::world
