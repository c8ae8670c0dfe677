#include "tgboa/plan/frame_analyzer.hpp"

#include <chrono>

#include "tgboa/plan/camera_model.hpp"
#include "tgboa/vision/prefilter.hpp"

namespace tgboa::plan {

namespace {
using Clock = std::chrono::steady_clock;
double us_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}
}  // namespace

FrameAnalyzer::FrameAnalyzer(const vision::VisionParams& vision, const CameraParams& camera, const PlanParams& plan)
    : vision_params_(vision),
      camera_params_(camera),
      plan_params_(plan),
      binarizer_(vision, horizon_camera(camera)),
      correlator_(vision) {}

void FrameAnalyzer::prepare(int width_px, int height_px) {
  if (grid_ && grid_->width_px() == width_px && grid_->height_px() == height_px) return;
  // Built aside first: a size the grid rejects (std::invalid_argument)
  // leaves the analyzer as it was, usable for the previous size (fuzzing
  // found the planner reset before the throw, then called through null).
  auto grid = std::make_unique<vision::RegionGrid>(width_px, height_px, vision_params_.grid_rows,
                                                   vision_params_.grid_cols);
  auto planner = std::make_unique<TrajectoryPlanner>(plan_params_, camera_params_, *grid);
  planner_ = std::move(planner);  // the old planner refers to the old grid: replace it first
  grid_ = std::move(grid);
  labeller_.reserve(width_px, height_px);
  rows_.reserve(width_px, height_px);
  binarizer_.reserve(width_px, height_px);
  filtered_.reserve(width_px, height_px);
  correlator_.reserve(width_px, height_px);
}

const FrameAnalysis& FrameAnalyzer::analyze(const core::GrayView& gray, int forced_region_id, int current_index,
                                            const vision::CameraAttitude* attitude) {
  prepare(gray.width_px, gray.height_px);
  const auto t0 = Clock::now();
  // As the pipeline's stages: the decision, then the labeller thresholds the
  // frame itself while it extracts runs (no mask is written).
  const core::GrayView seen = vision::prefiltered(vision_params_.prefilter, gray, filtered_);
  const vision::BinarizeDecision decision = binarizer_.decide(seen, rows_, attitude);
  result_.threshold = decision.threshold;
  result_.decision = decision;
  const auto t1 = Clock::now();
  result_.components = labeller_.process(seen, decision);
  const auto t2 = Clock::now();
  correlator_.process(result_.components, *grid_, result_.occupancy);
  const auto t3 = Clock::now();
  result_.plan = planner_->plan(result_.occupancy, Eigen::Vector3d::Zero(), forced_region_id, current_index);
  const auto t4 = Clock::now();
  result_.timing_us = StageTimesUs{us_between(t0, t1), us_between(t1, t2), us_between(t2, t3), us_between(t3, t4),
                                   us_between(t0, t4)};
  return result_;
}

}  // namespace tgboa::plan
