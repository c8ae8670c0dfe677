#include "tgboa/demo/demo_runner.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <thread>

#include "tgboa/demo/camera_video.hpp"
#include "tgboa/demo/world_frame_source.hpp"
#include "tgboa/flight/closed_loop.hpp"
#include "tgboa/flight/fly.hpp"
#include "tgboa/pipeline/simulated_vehicle.hpp"

namespace tgboa::demo {

namespace {

double time_limit_for(const world::World& world, const FlightSettings& s) {
  return s.demo.time_limit_s > 0.0 ? s.demo.time_limit_s
                                   : default_time_limit_s(world, s.pipeline.reference.cruise_speed_m_s);
}

}  // namespace

WorldFlight fly_world(const world::World& world, const FlightSettings& settings) {
  WorldFlight out;
  out.time_limit_s = time_limit_for(world, settings);
  pipeline::PipelineConfig config = settings.pipeline;
  config.simulation.initial_position_m = {world.start_m.x(), world.start_m.y(), world.start_m.z()};
  config.has_goal = true;
  config.goal_world_m = world.goal_m;
  config.lock_step = settings.transport == Transport::kDirect;
  // The vehicle's feedback is the closed loop's edge: the camera renders
  // from the pose it reports, the plan thread aims from it.
  pipeline::SimulatedVehicle vehicle(config);
  pipeline::VehicleFeedback& feedback = vehicle.feedback();

  std::optional<CameraVideo> video;
  if (!settings.video_path.empty()) {
    const int video_fps = std::max(1, static_cast<int>(std::lround(settings.demo.fps_hz / settings.demo.video_every_frames)));
    video.emplace(settings.video_path, settings.width_px, settings.height_px, video_fps, config.vision.grid_rows,
                  config.vision.grid_cols);
  }
  // The truth is scored where frames are matched exactly: lock-step.
  std::optional<RegionTruth> truth;
  if (settings.transport == Transport::kDirect) {
    truth.emplace(config.vision, settings.width_px, settings.height_px, world.obstacles.size());
  }
  WorldView view(world, config.camera, settings.width_px, settings.height_px, settings.render, settings.demo,
                 out.time_limit_s, settings.render_seed, video ? &*video : nullptr, settings.interrupt,
                 truth ? &*truth : nullptr);

  if (settings.transport == Transport::kDirect) {
    WorldFrameSource source(view, feedback);
    out.run = pipeline::run_pipeline(config, pipeline::PipelineParts{source, &vehicle, {&*truth}});
    out.regions = truth->score();
    if (out.run.error) {
      out.error = out.run.error->stage + ": " + out.run.error->what;
    } else if (!out.run.source_end.ok) {
      out.error = out.run.source_end.message;
    }
  } else {
    if (!settings.make_rtp_source) throw std::invalid_argument("fly_world: RTP transport without a receiving source");
    std::unique_ptr<pipeline::FrameSource> receiver = settings.make_rtp_source();
    ingest::RtpSenderParams sender = settings.sender;
    sender.width_px = settings.width_px;
    sender.height_px = settings.height_px;
    sender.fps = static_cast<int>(std::lround(settings.demo.fps_hz));
    WorldStreamer streamer(view, feedback, sender);
    std::string stream_error;
    std::thread streaming([&] {
      try {
        stream_error = streamer.run([&] { receiver->stop(); });
      } catch (const std::exception& e) {
        stream_error = e.what();
        receiver->stop();
      }
    });
    out.run = pipeline::run_pipeline(config, pipeline::PipelineParts{*receiver, &vehicle, {}});
    streamer.stop();  // the receiver ended on its own (error): stop streaming too
    streaming.join();
    out.error = stream_error;
    if (out.error.empty() && out.run.error) out.error = out.run.error->stage + ": " + out.run.error->what;
    if (out.error.empty() && !out.run.source_end.ok) out.error = out.run.source_end.message;
  }
  if (video) {
    const ingest::Status st = video->finish();
    if (!st.ok && out.error.empty()) out.error = "camera video: " + st.message;
  }
  out.outcome = view.judge().outcome();
  if (!view.judge().over()) out.outcome.final_position_m = out.run.control.final_state.position_m();
  if (out.run.control.diverged) out.outcome.diverged = true;
  // What the failure causes need of the pipeline (flight_judge.hpp): the
  // control thread's mode when the flight ended, and the truth's word on
  // the obstacle hit (lock-step only; unknown over RTP).
  out.outcome.held_at_end = holding_for_lack_of_free_region(out.run.control.final_mode);
  if (truth && out.outcome.collided_obstacle >= 0) {
    out.outcome.collided_sight = truth->sight(static_cast<std::size_t>(out.outcome.collided_obstacle));
  }
  return out;
}

FlightOutcome fly_baseline(const world::World& world, const FlightSettings& settings) {
  const pipeline::PipelineConfig& c = settings.pipeline;
  dynamics::SimulationParams simulation = c.simulation;
  simulation.initial_position_m = {world.start_m.x(), world.start_m.y(), world.start_m.z()};
  flight::ClosedLoop loop(c.vehicle, simulation, c.control, c.reference);
  const Eigen::Vector3d to_goal = world.goal_m - world.start_m;
  loop.start_plan(plan::ReferencePlan::from_vector(to_goal, 1, c.plan.hold_s, 0));
  FlightJudge judge(world, settings.demo.drone_radius_m, settings.demo.goal_radius_m, time_limit_for(world, settings));
  // Refereed at the camera rate, as the closed-loop flight is.
  const auto steps_per_sample =
      std::max(1L, std::lround(1.0 / (settings.demo.fps_hz * loop.step_s())));
  judge.update(loop.time_s(), loop.state().position_m());
  if (judge.over()) return judge.outcome();
  // The judge's time limit ends every flight; a non-finite state is refereed
  // at once (the judge calls it diverged) since the flight ends there.
  (void)flight::fly_for(loop, std::numeric_limits<long long>::max(), [&](const flight::Step& s) {
    if (s.finite() && (s.index + 1) % steps_per_sample != 0) return true;
    judge.update(s.loop->time_s(), s.loop->state().position_m());
    return !judge.over();
  });
  return judge.outcome();
}

}  // namespace tgboa::demo
