#pragma once
// The plan stage's per-frame decision: which region the selector picks, which
// trajectory is flown (ReplanPolicy), and, when flying to a goal (tgboa
// demo), the closed-loop rules the paper leaves out because its camera never
// moves:
//
// - the goal direction is the goal seen from the vehicle's published pose,
//   in the level body frame (yaw removed), so the selector aims at it;
// - floor masking: a free region whose target would end below min_altitude_m
//   is treated as blocked (levelled off, its direction would be one the
//   camera did not check);
// - final approach: the goal nearer than final_approach_m and the region it
//   is seen in free, or the goal just behind (where the vehicle came from):
//   fly straight to it (levelled off at the floor) instead of to a region;
// - a goal nearer than the planning distance: the region's vector is scaled
//   to stop at the goal's depth rather than fly past it;
// - nothing free: hold; after escape_after_s of stream time blocked (0:
//   never, the paper profile) the escape manoeuvre: back off
//   escape_backoff_m and climb escape_climb_m, then look again.
//
// Not aiming (no vehicle snapshot) it is the paper's behaviour: the region
// chosen by the planner, kept or replaced by ReplanPolicy, hold when nothing
// is free (and the escape when escape_after_s > 0).
//
// A plain class: no threads, queues, clocks or I/O; deterministic (a function
// of the frames, the snapshots and their PTS). update() is noexcept and does
// not allocate.
//
// Threading: not thread-safe. One instance, owned by the plan thread; every
// method is called from the plan thread only.

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "tgboa/pipeline/pipeline_params.hpp"
#include "tgboa/pipeline/replan_policy.hpp"
#include "tgboa/pipeline/vehicle_feedback.hpp"
#include "tgboa/plan/plan_params.hpp"
#include "tgboa/plan/reference_plan.hpp"
#include "tgboa/plan/trajectory_planner.hpp"
#include "tgboa/vision/correlator.hpp"
#include "tgboa/vision/region_grid.hpp"

namespace tgboa::pipeline {

class GoalPlanner {
 public:
  // forced_region_id > 0 reproduces a hand-picked run (--select K);
  // goal_world_m is only used on frames that get a vehicle snapshot.
  GoalPlanner(const PipelineParams& pipeline, const plan::PlanParams& plan, int forced_region_id,
              const Eigen::Vector3d& goal_world_m) noexcept;

  // What the plan stage puts in the PlanMessage and the FrameRecord.
  struct Decision {
    plan::ReferencePlan plan;  // body-frame offsets from the position where the plan starts
    int flown_region = 0;      // region id flown (0: hold or escape)
    bool switched = false;     // ReplanPolicy's decision changed on this frame
    bool restart = false;      // the final approach starts now: fly it even if flown_region is unchanged
    bool escape = false;       // plan is the escape manoeuvre
    int selected_region = 0;   // the selector's choice this frame (0: none free), for the frame record
  };

  // Plan thread. One frame: occupancy as vision saw it; planner and grid of
  // the frame's size (the planner's goal direction is set when aiming);
  // vehicle: its latest published state when flying to the goal, nullopt
  // otherwise; pts_ns: the frame's stream time (dwell and escape timers).
  [[nodiscard]] Decision update(const vision::Occupancy& occupancy, plan::TrajectoryPlanner& planner,
                                const vision::RegionGrid& grid, const std::optional<VehicleSnapshot>& vehicle,
                                std::int64_t pts_ns) noexcept;

  // Plan thread: the region index flown now (-1: hold or nothing yet).
  [[nodiscard]] int current_index() const noexcept { return policy_.current_index(); }

 private:
  ReplanPolicy policy_;
  int forced_region_id_;
  Eigen::Vector3d goal_world_m_;
  int waypoint_count_;
  double hold_s_;
  double min_altitude_m_;
  double final_approach_m_;
  double escape_backoff_m_;
  double escape_climb_m_;
  std::int64_t escape_after_ns_;
  bool blocked_ = false;
  bool approaching_ = false;
  std::int64_t blocked_since_pts_ns_ = 0;
  vision::Occupancy usable_;  // this frame's occupancy after floor masking
};

}  // namespace tgboa::pipeline
