#include <gtest/gtest.h>

#include <set>

#include "tgboa/vision/region_grid.hpp"

namespace tgboa::vision {
namespace {

TEST(RegionGrid, NumbersThePaperRegionsAsDesignMdSays) {
  const RegionGrid g(640, 480, 4, 4);
  ASSERT_EQ(g.region_count(), 13);
  // docs/design.md (Geometry): (row, col) of R2..R13.
  const int expected[13][2] = {{-1, -1}, {1, 3}, {0, 3}, {0, 2}, {0, 1}, {0, 0}, {1, 0},
                               {2, 0},   {3, 0}, {3, 1}, {3, 2}, {3, 3}, {2, 3}};
  for (int id = 2; id <= 13; ++id) {
    EXPECT_EQ(g.cell_region(expected[id - 1][0], expected[id - 1][1]), id - 1) << "R" << id;
  }
  for (int r = 1; r <= 2; ++r) {
    for (int c = 1; c <= 2; ++c) EXPECT_EQ(g.cell_region(r, c), 0);
  }
  const Region& r1 = g.region(0);
  EXPECT_EQ(r1.rect.x_px, 160);
  EXPECT_EQ(r1.rect.y_px, 120);
  EXPECT_EQ(r1.rect.width_px, 320);
  EXPECT_EQ(r1.rect.height_px, 240);
  EXPECT_DOUBLE_EQ(r1.centre_u_px, 320.0);
  EXPECT_DOUBLE_EQ(r1.centre_v_px, 240.0);
  const Region& r7 = g.region(6);
  EXPECT_DOUBLE_EQ(r7.centre_u_px, 80.0);
  EXPECT_DOUBLE_EQ(r7.centre_v_px, 180.0);
}

TEST(RegionGrid, NeighboursOfTheCentreAreAllBorderCells) {
  const RegionGrid g(640, 480, 4, 4);
  EXPECT_EQ(g.neighbours(0).size(), 12u);
  // R6 (corner 0,0) touches R5, R7 and R1.
  EXPECT_EQ(g.neighbours(5), (std::vector<int>{0, 4, 6}));
}

void expect_exact_cover(const RegionGrid& g) {
  // Every pixel in exactly one cell, every cell in exactly one region, ids dense.
  std::set<int> ids;
  long long area = 0;
  for (int r = 0; r < g.rows(); ++r) {
    for (int c = 0; c < g.cols(); ++c) ids.insert(g.cell_region(r, c));
  }
  EXPECT_EQ(static_cast<int>(ids.size()), g.region_count());
  EXPECT_EQ(*ids.begin(), 0);
  EXPECT_EQ(*ids.rbegin(), g.region_count() - 1);
  for (int y = 0; y < g.height_px(); ++y) {
    ASSERT_GE(g.row_begin_px(g.row_of_y(y) + 1), y + 1);
    ASSERT_LE(g.row_begin_px(g.row_of_y(y)), y);
  }
  for (int x = 0; x < g.width_px(); ++x) {
    ASSERT_GE(g.col_begin_px(g.col_of_x(x) + 1), x + 1);
    ASSERT_LE(g.col_begin_px(g.col_of_x(x)), x);
  }
  for (const Region& reg : g.regions()) area += static_cast<long long>(reg.rect.width_px) * reg.rect.height_px;
  EXPECT_EQ(area, static_cast<long long>(g.width_px()) * g.height_px());
}

TEST(RegionGrid, GeneralisesToOtherGridsAndSizes) {
  const RegionGrid odd(641, 479, 3, 3);
  EXPECT_EQ(odd.region_count(), 9);
  EXPECT_EQ(odd.cell_region(1, 2), 1);  // R2 right of centre, angle 0
  EXPECT_EQ(odd.cell_region(0, 2), 2);  // then counter-clockwise: up-right
  expect_exact_cover(odd);

  const RegionGrid six(1280, 720, 6, 6);
  EXPECT_EQ(six.region_count(), 33);
  EXPECT_EQ(six.region(1).ring, 1);
  EXPECT_EQ(six.region(32).ring, 2);
  EXPECT_EQ(six.cell_region(2, 4), 1);  // inner ring starts right of centre
  expect_exact_cover(six);

  expect_exact_cover(RegionGrid(101, 77, 4, 5));
  expect_exact_cover(RegionGrid(640, 480, 16, 16));
}

TEST(RegionGrid, RejectsBadShapes) {
  EXPECT_THROW(RegionGrid(640, 480, 2, 4), std::invalid_argument);
  EXPECT_THROW(RegionGrid(640, 480, 4, 17), std::invalid_argument);
  EXPECT_THROW(RegionGrid(3, 480, 4, 4), std::invalid_argument);
}

}  // namespace
}  // namespace tgboa::vision
