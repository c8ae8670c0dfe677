#pragma once
// What the ground station is shown on top of the camera: the region grid,
// the blocked regions shaded and crossed, the flown region framed with an
// arrow from the image centre (where the vehicle looks) to its centre, and
// one line of text (frame seq, flight mode, flown region, the vehicle link's
// note). Drawn in grey, in place, on the frame the encoder sends: the view
// is H.264 of the Y plane only, like the camera tgboa reads.
//
// Threading: a pure function of its arguments; the encoder thread of
// GroundView calls it. Not for the hot path (OpenCV drawing, text).

#include <array>
#include <cstdint>
#include <string_view>

#include <opencv2/core.hpp>

#include "tgboa/pipeline/telemetry.hpp"
#include "tgboa/vision/region_grid.hpp"

namespace tgboa::view {

struct ViewAnnotation {
  std::uint64_t seq = 0;
  int region_count = 0;
  std::array<std::uint64_t, vision::kMaxRegions / 64> free_bits{};  // bit i: region index i is free
  int flown = 0;  // 1-based region id the vehicle is told to fly; 0: hold
  bool has_mode = false;
  pipeline::FlightMode mode = pipeline::FlightMode::kWaiting;
  std::string_view note;  // e.g. "vehicle_link ok OFFBOARD"; may be empty

  [[nodiscard]] bool is_free(int index) const noexcept {
    return index >= 0 && index < region_count &&
           ((free_bits[static_cast<std::size_t>(index / 64)] >> (index % 64)) & 1u) != 0;
  }
};

// The annotation of a decided frame, as the plan thread recorded it.
[[nodiscard]] ViewAnnotation annotation_of(const pipeline::FrameRecord& record) noexcept;

// Line width of the grid, the frame and the arrow for a frame this wide (px);
// grows with the frame so the lines survive the encoder at any size.
[[nodiscard]] int view_line_px(int width_px) noexcept;

// The band at the bottom of the frame where the text line is written; the
// overlay changes no pixel outside the grid lines, blocked regions, flown
// frame, arrow and this band.
[[nodiscard]] cv::Rect view_text_band(int width_px, int height_px) noexcept;

// Draws the annotation on gray (CV_8UC1, the grid's size) in place. Throws
// std::invalid_argument when gray is not 8-bit gray of the grid's size.
void draw_view_overlay(cv::Mat& gray, const vision::RegionGrid& grid, const ViewAnnotation& annotation);

}  // namespace tgboa::view
