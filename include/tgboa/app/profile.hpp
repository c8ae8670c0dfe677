#pragma once
// The run profile: every stage's settings table under one YAML document.
// pipelines/paper.yaml reproduces the paper and equals the built-in default
// (a test checks that). Loaded once at start-up, then passed around const.

#include <string>

#include "tgboa/autopilot/mavlink_params.hpp"
#include "tgboa/control/controller_params.hpp"
#include "tgboa/demo/demo_params.hpp"
#include "tgboa/dynamics/simulation_params.hpp"
#include "tgboa/dynamics/vehicle_params.hpp"
#include "tgboa/ingest/ingest_params.hpp"
#include "tgboa/pipeline/pipeline.hpp"
#include "tgboa/pipeline/pipeline_params.hpp"
#include "tgboa/plan/plan_params.hpp"
#include "tgboa/plan/reference_params.hpp"
#include "tgboa/sitl/autopilot_params.hpp"
#include "tgboa/vision/vision_params.hpp"
#include "tgboa/world/render_params.hpp"
#include "tgboa/world/world_generator.hpp"

namespace tgboa::app {

struct Profile {
  plan::CameraParams camera;
  vision::VisionParams vision;
  plan::PlanParams plan;
  plan::ReferenceParams reference;
  dynamics::VehicleParams vehicle;
  control::ControllerParams control;
  dynamics::SimulationParams simulation;
  ingest::IngestParams ingest;
  pipeline::PipelineParams pipeline;
  world::WorldGenParams world;
  world::RenderParams render;
  demo::DemoParams demo;
  autopilot::MavlinkParams mavlink;
  sitl::AutopilotParams sitl;

  template <class V>
  void visit(V& v) {
    v.section("camera", camera, "Pinhole camera model of docs/design.md; the camera looks along body x (FLU).");
    v.section("vision", vision, "Binarisation, connected components and region correlation (paper section 2.2).");
    v.section("plan", plan, "Trajectory generation and region selection (paper section 2.3).");
    v.section("reference", reference, "How a plan becomes the controller's reference (paper section 3.1).");
    v.section("vehicle", vehicle, "Quadrotor model of section 2.4.1 with Table 2's parameters (F-450).");
    v.section("control", control, "PI-like backstepping controller of sections 2.4.2-2.4.5 (docs/controller.md).");
    v.section("simulation", simulation, "Closed-loop simulation (`tgboa simulate`): step and disturbances.");
    v.section("ingest", ingest, "Video input: RTP over UDP, files and test patterns (GStreamer, docs/ingest.md).");
    v.section("pipeline", pipeline, "The real-time pipeline: frame pool, 1 kHz control thread, replanning, telemetry.");
    v.section("world", world, "`tgboa demo`: the seeded random worlds between start f_A and goal f_B (docs/world.md).");
    v.section("render", render, "`tgboa demo`: the world camera (its style and mount, looking along body x; docs/world.md).");
    v.section("demo", demo, "`tgboa demo`: the closed-loop flight (vehicle size, goal, time limit; docs/demo.md).");
    v.section("sitl", sitl, "`tgboa sitl`: the simulated PX4-like autopilot (modes, rates, setpoint shaping; docs/sitl.md).");
    v.section("mavlink", mavlink, "`tgboa live --mavlink`: the link to a real autopilot (setpoints, obstacles, failsafes; docs/mavlink.md).");
  }
  void validate() const {
    camera.validate();
    vision.validate();
    plan.validate();
    reference.validate();
    vehicle.validate();
    control.validate();
    simulation.validate();
    ingest.validate();
    pipeline.validate();
    world.validate();
    render.validate();
    demo.validate();
    mavlink.validate();
    sitl.validate();
  }
};

// The built-in default (the paper's settings), or the profile in path.
// Throws core::ConfigError naming the key on any problem.
[[nodiscard]] Profile load_profile(const std::string& path);

// The closed-loop demo's built-in profile: the paper's, with the changes a
// flight to a goal needs (cruise references, replanning towards the goal, an
// escape climb, a contrast floor; docs/demo.md). pipelines/demo.yaml lists
// exactly these changes (a test checks it). With a path, that file is read
// on top of them.
[[nodiscard]] Profile demo_profile();
[[nodiscard]] Profile load_demo_profile(const std::string& path);

// The pipeline's settings from a profile (telemetry outputs left empty).
[[nodiscard]] pipeline::PipelineConfig pipeline_config(const Profile& profile, bool lock_step);

}  // namespace tgboa::app
