#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tgboa/world/world.hpp"

namespace tgboa::world {
namespace {

TEST(Obstacle, BoxDistanceIsExactOutsideOnEdgesAndInside) {
  const Obstacle box = Obstacle::box({10, 0, 2}, {2, 4, 4});  // x 9..11, y -2..2, z 0..4
  EXPECT_DOUBLE_EQ(box.signed_distance_m({5, 0, 2}), 4.0);          // in front of the face
  EXPECT_DOUBLE_EQ(box.signed_distance_m({12, 5, 2}), std::hypot(1.0, 3.0));  // beside an edge
  EXPECT_DOUBLE_EQ(box.signed_distance_m({12, 3, 6}), std::sqrt(1.0 + 1.0 + 4.0));  // off a corner
  EXPECT_DOUBLE_EQ(box.signed_distance_m({9, 0, 2}), 0.0);          // on the surface
  EXPECT_DOUBLE_EQ(box.signed_distance_m({10, 0, 2}), -1.0);        // centre: 1 m to the x faces
  EXPECT_DOUBLE_EQ(box.signed_distance_m({10, 1.5, 2}), -0.5);      // nearest is the y face
}

TEST(Obstacle, PoleIsACappedVerticalCylinderStandingOnTheGround) {
  const Obstacle pole = Obstacle::pole(3, 4, 0.5, 6);
  EXPECT_DOUBLE_EQ(pole.signed_distance_m({0, 0, 3}), 4.5);            // 5 m to the axis
  EXPECT_DOUBLE_EQ(pole.signed_distance_m({3, 4, 8}), 2.0);            // above the top cap
  EXPECT_DOUBLE_EQ(pole.signed_distance_m({3, 4, -1}), 1.0);           // below the ground end
  EXPECT_DOUBLE_EQ(pole.signed_distance_m({3, 6.5, 9}), std::hypot(2.0, 3.0));  // off the rim
  EXPECT_DOUBLE_EQ(pole.signed_distance_m({3, 4, 3}), -0.5);           // on the axis: the side is nearest
  EXPECT_NEAR(pole.signed_distance_m({3, 4, 5.8}), -0.2, 1e-12);       // near the top: the cap is nearest
  // center_m.z plays no part: a pole always spans z = 0 .. height.
  Obstacle lifted = pole;
  lifted.center_m.z() = 100.0;
  EXPECT_DOUBLE_EQ(lifted.signed_distance_m({3, 4, 8}), 2.0);
}

TEST(Obstacle, SphereDistanceIsRadial) {
  const Obstacle sphere = Obstacle::sphere({0, 0, 5}, 2);
  EXPECT_DOUBLE_EQ(sphere.signed_distance_m({0, 6, 5}), 4.0);
  EXPECT_DOUBLE_EQ(sphere.signed_distance_m({0, 0, 5}), -2.0);
  EXPECT_DOUBLE_EQ(sphere.signed_distance_m({3, 4, 5}), 3.0);
}

TEST(World, ClearanceIsTheNearestObstacleAndInfiniteWhenEmpty) {
  World w;
  EXPECT_EQ(clearance_m(w, {0, 0, 0}), std::numeric_limits<double>::infinity());
  EXPECT_FALSE(collides(w, {0, 0, 0}, 1e6));
  w.obstacles.push_back(Obstacle::sphere({10, 0, 1}, 1));
  w.obstacles.push_back(Obstacle::pole(0, 4, 0.5, 3));
  EXPECT_DOUBLE_EQ(clearance_m(w, {0, 0, 1}), 3.5);
  EXPECT_TRUE(collides(w, {0, 0, 1}, 3.6));
  EXPECT_FALSE(collides(w, {0, 0, 1}, 3.4));
  // The ground is not an obstacle: deep below z = 0, far from both solids.
  EXPECT_FALSE(collides(w, {-50, -50, -10}, 0.5));
}

TEST(World, SegmentCollidesOnlyWhenTheSweptSphereTouches) {
  World w;
  w.obstacles.push_back(Obstacle::pole(20, 0.6, 0.1, 5));  // thin, 0.5 m beside the line
  const Eigen::Vector3d a(0, 0, 1.5), b(40, 0, 1.5);
  EXPECT_TRUE(segment_collides(w, a, b, 0.6));
  EXPECT_FALSE(segment_collides(w, a, b, 0.4));
  EXPECT_FALSE(segment_collides(w, a, {19, 0, 1.5}, 0.6));  // stops before it
  EXPECT_FALSE(segment_collides(World{}, a, b, 10.0));
}

}  // namespace
}  // namespace tgboa::world
