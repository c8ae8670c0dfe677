#pragma once
// The whole TGBOA chain on one frame, single-threaded: Otsu -> components ->
// region correlation -> trajectory. Used by `tgboa analyze`, the benchmarks
// and the tests; the real-time pipeline runs the same algorithm objects, one
// per stage thread. Not thread-safe.
//
// analyze() does no heap allocation once a frame of the same size has been
// seen (the grid and buffers are rebuilt only when the size changes).

#include <memory>
#include <optional>

#include "tgboa/core/gray_view.hpp"
#include "tgboa/core/image_buffer.hpp"
#include "tgboa/plan/plan.hpp"
#include "tgboa/plan/trajectory_planner.hpp"
#include "tgboa/vision/components.hpp"
#include "tgboa/vision/correlator.hpp"
#include "tgboa/vision/otsu.hpp"
#include "tgboa/vision/region_grid.hpp"

namespace tgboa::plan {

struct StageTimesUs {
  double binarize = 0.0;
  double label = 0.0;
  double correlate = 0.0;
  double plan = 0.0;
  double total = 0.0;
};

struct FrameAnalysis {
  int threshold = 0;                   // Otsu's (the sky band's with a horizon)
  vision::BinarizeDecision decision;   // polarity and, with a horizon, the ground band's split
  vision::ComponentSet components;  // views into the analyzer's buffers
  vision::Occupancy occupancy;
  Plan plan;
  StageTimesUs timing_us;
};

class FrameAnalyzer {
 public:
  FrameAnalyzer(const vision::VisionParams& vision, const CameraParams& camera, const PlanParams& plan);

  // Builds the grid and buffers for this frame size ahead of time (allocates).
  void prepare(int width_px, int height_px);

  // forced_region_id > 0 is --select K; current_index feeds the hysteresis.
  // attitude: the camera's at capture, for vision.horizon = attitude (null:
  // a level camera).
  const FrameAnalysis& analyze(const core::GrayView& gray, int forced_region_id = 0, int current_index = -1,
                               const vision::CameraAttitude* attitude = nullptr);

  [[nodiscard]] const FrameAnalysis& last() const noexcept { return result_; }
  [[nodiscard]] const vision::RegionGrid& grid() const noexcept { return *grid_; }
  [[nodiscard]] const TrajectoryPlanner& planner() const noexcept { return *planner_; }
  [[nodiscard]] const vision::RegionCorrelator& correlator() const noexcept { return correlator_; }

 private:
  vision::VisionParams vision_params_;
  CameraParams camera_params_;
  PlanParams plan_params_;
  core::ImageBuffer filtered_;  // the frame after vision.prefilter
  vision::Binarizer binarizer_;
  vision::RowBounds rows_;  // the decision's, while result_ holds it
  vision::ComponentLabeller labeller_;
  vision::RegionCorrelator correlator_;
  std::unique_ptr<vision::RegionGrid> grid_;
  std::unique_ptr<TrajectoryPlanner> planner_;
  FrameAnalysis result_;
};

}  // namespace tgboa::plan
