#include "tgboa/autopilot/obstacle_cells.hpp"

#include <algorithm>
#include <cmath>

namespace tgboa::autopilot {

namespace {
constexpr double kRadToDeg = 57.29577951308232;
}  // namespace

mavlink::ObstacleDistance obstacle_distance(const vision::RegionGrid& grid, const plan::CameraModel& camera,
                                            const std::uint64_t* free_bits, int region_count,
                                            const ObstacleCellSettings& s, std::uint64_t time_usec) noexcept {
  mavlink::ObstacleDistance od;
  od.time_usec = time_usec;
  od.sensor_type = mavlink::mav::kDistanceSensorUnknown;
  od.frame = mavlink::mav::kFrameBodyFrd;
  od.distances.fill(mavlink::ObstacleDistance::kUnknown);
  const auto planning_cm = static_cast<std::uint16_t>(std::clamp(std::lround(s.planning_distance_m * 100.0), 1L, 65533L));
  od.max_distance = planning_cm;
  od.min_distance = static_cast<std::uint16_t>(std::clamp(std::lround(s.min_distance_m * 100.0), 0L, static_cast<long>(planning_cm)));
  const double inc = s.increment_deg;
  od.increment_f = static_cast<float>(inc);
  od.increment = static_cast<std::uint8_t>(std::lround(inc) == inc ? inc : 0.0);

  auto angle_deg = [&](double u_px) { return std::atan((u_px - camera.cx_px()) / camera.fx_px()) * kRadToDeg; };
  const double view_left_deg = angle_deg(0.0);
  const double view_right_deg = angle_deg(static_cast<double>(grid.width_px()));
  const double first_deg = std::ceil(view_left_deg / inc - 1e-9) * inc;
  od.angle_offset = static_cast<float>(first_deg);
  const auto max_cells = static_cast<int>(mavlink::ObstacleDistance::kCells);
  const int cells_in_view =
      std::clamp(static_cast<int>(std::floor((view_right_deg - first_deg) / inc + 1e-9)) + 1, 0, max_cells);

  for (int c = 0; c < cells_in_view; ++c) {
    const double centre = first_deg + c * inc;
    const double lo = centre - inc / 2.0;
    const double hi = centre + inc / 2.0;
    bool blocked = false;
    for (int i = 0; i < region_count && i < grid.region_count() && !blocked; ++i) {
      if ((free_bits[i / 64] >> (i % 64)) & 1u) continue;
      const vision::PixelRect& r = grid.region(i).rect;
      const double r_lo = angle_deg(r.x_px);
      const double r_hi = angle_deg(r.x_px + r.width_px);
      blocked = r_lo < hi && r_hi > lo;
    }
    od.distances[static_cast<std::size_t>(c)] =
        blocked ? planning_cm : static_cast<std::uint16_t>(planning_cm + 1);
  }
  return od;
}

}  // namespace tgboa::autopilot
