#pragma once
// What the camera saw, as OBSTACLE_DISTANCE (frame BODY_FRD): so the
// autopilot's own avoidance (ArduPilot's proximity / simple avoidance, PX4's
// collision prevention) can use it even when tgboa does not steer.
//
// The array covers the full circle in cells of increment_deg (72 cells of
// 5 degrees); cell i is centred at angle_offset + i * increment, positive
// clockwise (to the right) from forward. angle_offset is the first multiple
// of the increment whose cell centre lies inside the camera's horizontal
// field of view: both autopilots accept whole multiples (PX4 bins at its own
// 5 degree resolution and expects offset and increment to be multiples of
// it). A cell in the view whose angular span overlaps the image columns of a
// blocked region reads the planning distance; a free one max_distance + 1
// (PX4 and ArduPilot: nothing within range); cells outside the view 65535
// (unknown). The horizontal angle of image column u is atan((u - cx) / fx).
//
// A pure function of the grid, the camera and the free set; noexcept, no
// allocation. Any thread.
#include <cstdint>

#include "tgboa/mavlink/messages.hpp"
#include "tgboa/plan/camera_model.hpp"
#include "tgboa/vision/region_grid.hpp"

namespace tgboa::autopilot {

struct ObstacleCellSettings {
  double increment_deg = 5.0;
  double min_distance_m = 0.2;
  double planning_distance_m = 10.0;  // a blocked cell reads this; max_distance too
};

// free_bits: bit i set when region i (id i + 1) is free, as in PlanMessage.
[[nodiscard]] mavlink::ObstacleDistance obstacle_distance(const vision::RegionGrid& grid,
                                                          const plan::CameraModel& camera,
                                                          const std::uint64_t* free_bits, int region_count,
                                                          const ObstacleCellSettings& settings,
                                                          std::uint64_t time_usec) noexcept;

}  // namespace tgboa::autopilot
