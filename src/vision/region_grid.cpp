#include "tgboa/vision/region_grid.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace tgboa::vision {

RegionGrid::RegionGrid(int width_px, int height_px, int grid_rows, int grid_cols)
    : width_px_(width_px), height_px_(height_px), rows_(grid_rows), cols_(grid_cols) {
  if (grid_rows < 3 || grid_cols < 3 || grid_rows > kMaxGridSide || grid_cols > kMaxGridSide) {
    throw std::invalid_argument("region grid must be between 3x3 and " + std::to_string(kMaxGridSide) + "x" +
                                std::to_string(kMaxGridSide) + " cells");
  }
  if (width_px < grid_cols || height_px < grid_rows) {
    throw std::invalid_argument("a " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                                " frame is too small for a " + std::to_string(grid_rows) + "x" +
                                std::to_string(grid_cols) + " region grid");
  }
  col_x_.resize(static_cast<std::size_t>(cols_) + 1);
  row_y_.resize(static_cast<std::size_t>(rows_) + 1);
  for (int c = 0; c <= cols_; ++c) col_x_[static_cast<std::size_t>(c)] = static_cast<int>(static_cast<long long>(c) * width_px / cols_);
  for (int r = 0; r <= rows_; ++r) row_y_[static_cast<std::size_t>(r)] = static_cast<int>(static_cast<long long>(r) * height_px / rows_);
  row_of_y_.resize(static_cast<std::size_t>(height_px));
  for (int r = 0; r < rows_; ++r) {
    for (int y = row_y_[static_cast<std::size_t>(r)]; y < row_y_[static_cast<std::size_t>(r) + 1]; ++y) row_of_y_[static_cast<std::size_t>(y)] = r;
  }

  col_of_x_.resize(static_cast<std::size_t>(width_px));
  for (int c = 0; c < cols_; ++c) {
    for (int x = col_x_[static_cast<std::size_t>(c)]; x < col_x_[static_cast<std::size_t>(c) + 1]; ++x) col_of_x_[static_cast<std::size_t>(x)] = c;
  }

  // Central block: the middle two rows/cols of an even side, the middle one of an odd side.
  const int r0 = rows_ % 2 == 0 ? rows_ / 2 - 1 : rows_ / 2;
  const int r1 = rows_ / 2;
  const int c0 = cols_ % 2 == 0 ? cols_ / 2 - 1 : cols_ / 2;
  const int c1 = cols_ / 2;

  struct Cell {
    int row, col, ring;
    double angle_rad;
  };
  std::vector<Cell> border;
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      if (r >= r0 && r <= r1 && c >= c0 && c <= c1) continue;
      const int dr = r < r0 ? r0 - r : (r > r1 ? r - r1 : 0);
      const int dc = c < c0 ? c0 - c : (c > c1 ? c - c1 : 0);
      // Angle measured counter-clockwise in the image (v grows downwards),
      // in cell units so the order does not depend on the aspect ratio.
      const double uc = (c + 0.5) - cols_ / 2.0;
      const double vc = (r + 0.5) - rows_ / 2.0;
      double a = std::atan2(-vc, uc);
      if (a < 0.0) a += 2.0 * std::numbers::pi;
      border.push_back(Cell{r, c, std::max(dr, dc), a});
    }
  }
  std::sort(border.begin(), border.end(), [](const Cell& a, const Cell& b) {
    if (a.ring != b.ring) return a.ring < b.ring;
    return a.angle_rad < b.angle_rad;
  });

  cell_region_.assign(static_cast<std::size_t>(rows_ * cols_), 0);
  regions_.clear();
  auto rect_of = [this](int ra, int rb, int ca, int cb) {
    PixelRect rect;
    rect.x_px = col_x_[static_cast<std::size_t>(ca)];
    rect.y_px = row_y_[static_cast<std::size_t>(ra)];
    rect.width_px = col_x_[static_cast<std::size_t>(cb) + 1] - rect.x_px;
    rect.height_px = row_y_[static_cast<std::size_t>(rb) + 1] - rect.y_px;
    return rect;
  };
  auto add_region = [this](const PixelRect& rect, int ring) {
    Region reg;
    reg.id = static_cast<int>(regions_.size()) + 1;
    reg.rect = rect;
    reg.centre_u_px = rect.x_px + rect.width_px / 2.0;
    reg.centre_v_px = rect.y_px + rect.height_px / 2.0;
    reg.ring = ring;
    regions_.push_back(reg);
  };
  add_region(rect_of(r0, r1, c0, c1), 0);
  for (const Cell& cell : border) {
    cell_region_[static_cast<std::size_t>(cell.row * cols_ + cell.col)] = static_cast<int>(regions_.size());
    add_region(rect_of(cell.row, cell.row, cell.col, cell.col), cell.ring);
  }

  neighbours_.assign(regions_.size(), {});
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      const int a = cell_region(r, c);
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr;
          const int cc = c + dc;
          if (rr < 0 || cc < 0 || rr >= rows_ || cc >= cols_) continue;
          const int b = cell_region(rr, cc);
          if (b == a) continue;
          auto& list = neighbours_[static_cast<std::size_t>(a)];
          if (std::find(list.begin(), list.end(), b) == list.end()) list.push_back(b);
        }
      }
    }
  }
  for (auto& list : neighbours_) std::sort(list.begin(), list.end());
}

}  // namespace tgboa::vision
