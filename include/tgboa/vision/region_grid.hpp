#pragma once
// The regions of the paper's Figure 3c, generalised to an R x C grid.
//
// The image is cut into grid_rows x grid_cols cells. R1 is the central block
// (2 x 2 cells for an even side, 1 for an odd one). The paper says R1 is
// "assigned concerning the UAV size" without giving a size; here it is fixed
// by the grid (for 4 x 4, half the image in each direction, which Tables 3-5
// require) and does not depend on the vehicle. Every other cell is a region
// of its own, numbered ring by ring outwards from R1, each ring
// counter-clockwise in the image starting just right of centre. For the
// default 4 x 4 grid this is the numbering of docs/design.md (Geometry):
// R2 (1,3), R3 (0,3), R4 (0,2), R5 (0,1), R6 (0,0), R7 (1,0), R8 (2,0),
// R9 (3,0), R10 (3,1), R11 (3,2), R12 (3,3), R13 (2,3) in (row, col).
//
// Cell boundaries are floor(i * W / C) and floor(j * H / R), so any frame size
// is covered exactly once. Immutable after construction: any thread may read.

#include <array>
#include <cstdint>
#include <vector>

#include "tgboa/vision/vision_params.hpp"

namespace tgboa::vision {

struct PixelRect {
  int x_px = 0;
  int y_px = 0;
  int width_px = 0;
  int height_px = 0;
};

struct Region {
  int id = 0;                 // 1-based, R1 is the central block
  PixelRect rect;             // bounding rectangle (exact for every region)
  double centre_u_px = 0.0;   // rect centre, continuous pixel coordinates
  double centre_v_px = 0.0;
  int ring = 0;               // 0 for R1, 1 for the cells around it, ...
};

class RegionGrid {
 public:
  RegionGrid() = default;
  // Throws std::invalid_argument for sizes below 1 px per cell or grids
  // outside [3, kMaxGridSide].
  RegionGrid(int width_px, int height_px, int grid_rows, int grid_cols);

  [[nodiscard]] int width_px() const noexcept { return width_px_; }
  [[nodiscard]] int height_px() const noexcept { return height_px_; }
  [[nodiscard]] int rows() const noexcept { return rows_; }
  [[nodiscard]] int cols() const noexcept { return cols_; }
  [[nodiscard]] int region_count() const noexcept { return static_cast<int>(regions_.size()); }
  // index = id - 1
  [[nodiscard]] const Region& region(int index) const noexcept { return regions_[static_cast<std::size_t>(index)]; }
  [[nodiscard]] const std::vector<Region>& regions() const noexcept { return regions_; }

  // Region index (id - 1) of a cell.
  [[nodiscard]] int cell_region(int row, int col) const noexcept {
    return cell_region_[static_cast<std::size_t>(row * cols_ + col)];
  }
  [[nodiscard]] int col_begin_px(int col) const noexcept { return col_x_[static_cast<std::size_t>(col)]; }
  [[nodiscard]] int row_begin_px(int row) const noexcept { return row_y_[static_cast<std::size_t>(row)]; }
  // Cell row of an image row, O(1).
  [[nodiscard]] int row_of_y(int y) const noexcept { return row_of_y_[static_cast<std::size_t>(y)]; }
  // Cell column of an image column, O(1).
  [[nodiscard]] int col_of_x(int x) const noexcept { return col_of_x_[static_cast<std::size_t>(x)]; }

  // Regions sharing an edge or a corner with region index i.
  [[nodiscard]] const std::vector<int>& neighbours(int index) const noexcept {
    return neighbours_[static_cast<std::size_t>(index)];
  }

 private:
  int width_px_ = 0, height_px_ = 0, rows_ = 0, cols_ = 0;
  std::vector<int> col_x_;  // cols + 1 boundaries
  std::vector<int> row_y_;  // rows + 1 boundaries
  std::vector<int> row_of_y_;
  std::vector<int> col_of_x_;
  std::vector<int> cell_region_;
  std::vector<Region> regions_;
  std::vector<std::vector<int>> neighbours_;
};

}  // namespace tgboa::vision
