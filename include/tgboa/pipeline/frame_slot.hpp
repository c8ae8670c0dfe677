#pragma once
// One preallocated frame and everything the stages compute from it. Slots
// travel between stage threads as indices through SPSC rings; exactly one
// stage owns a slot at a time (the ring hand-over is the synchronisation),
// so no field needs to be atomic. All buffers are reserved at start-up for
// PipelineParams::max_width_px x max_height_px (and 64 Ki runs per frame).

#include <cstdint>

#include "tgboa/core/image_buffer.hpp"
#include "tgboa/vision/components.hpp"
#include "tgboa/vision/correlator.hpp"
#include "tgboa/vision/otsu.hpp"

namespace tgboa::pipeline {

using SlotIndex = std::uint32_t;
inline constexpr SlotIndex kEndOfStream = 0xFFFFFFFFu;  // flows down the chain once, last

// CLOCK_MONOTONIC timestamps taken as the frame leaves each stage.
struct FrameTimes {
  std::int64_t arrival_ns = 0;     // pulled from the appsink (or produced in-process)
  std::int64_t ingested_ns = 0;    // copied into the slot, handed to binarize
  std::int64_t binarized_ns = 0;
  std::int64_t labelled_ns = 0;
  std::int64_t correlated_ns = 0;
  std::int64_t planned_ns = 0;     // the plan is in the controller's mailbox
};

struct FrameSlot {
  std::uint64_t seq = 0;
  std::int64_t pts_ns = 0;
  bool has_capture_time = false;
  std::int64_t capture_unix_ns = 0;  // sender's capture time (RFC 6051), Unix epoch
  // The camera's attitude at capture, with vision.horizon: attitude (the
  // source's, else the vehicle's at the frame's capture or arrival).
  bool has_attitude = false;
  vision::CameraAttitude attitude;
  FrameTimes t;
  core::ImageBuffer gray;
  core::ImageBuffer filtered;         // gray after vision.prefilter (unused without one)
  core::GrayView vision_gray;         // what binarize decided on and label thresholds: gray or filtered
  vision::BinarizeDecision decision;  // the binarize stage's; the label stage thresholds vision_gray with it
  vision::RowBounds row_bounds;       // a row-by-row band's bounds; decision.rows points here
  int threshold = 0;
  vision::ComponentLabeller labeller;  // its buffers hold this frame's runs and objects
  vision::ComponentSet components;
  vision::Occupancy occupancy;

  void reserve(int max_width_px, int max_height_px) {
    gray.reserve(max_width_px, max_height_px);
    filtered.reserve(max_width_px, max_height_px);
    row_bounds.reserve(max_width_px, max_height_px);
    // Typical frames have a few thousand runs; reserving the W*H/2 worst case
    // for every slot would cost hundreds of MB. A noisier frame grows its
    // slot once (counted) and the slot keeps the capacity.
    labeller.reserve(max_width_px, max_height_px, vision::ComponentLabeller::kDefaultRunCapacity);
  }
};

}  // namespace tgboa::pipeline
