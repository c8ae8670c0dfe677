#include "tgboa/sitl/mavlink_flight.hpp"

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>

#include "tgboa/autopilot/mavlink_vehicle.hpp"
#include "tgboa/mavlink/link.hpp"
#include "tgboa/sitl/sitl_runner.hpp"

namespace tgboa::sitl {

demo::WorldFlight fly_world_mavlink(const world::World& world, const demo::FlightSettings& settings,
                                    const MavlinkFlightSettings& m) {
  if (!settings.make_rtp_source) throw std::invalid_argument("fly_world_mavlink: no receiving RTP source");
  const pipeline::PipelineConfig& base = settings.pipeline;
  std::atomic<bool> stop_sitl{false};

  SitlSettings ss;
  ss.world = world;
  ss.vehicle = base.vehicle;
  ss.simulation = base.simulation;
  ss.control = base.control;
  ss.autopilot = m.autopilot;
  ss.autopilot.auto_offboard = true;
  ss.camera = base.camera;
  ss.render = settings.render;
  ss.demo = settings.demo;
  ss.sender = settings.sender;
  ss.sender.host = "127.0.0.1";
  ss.sender.port = m.rtp_port;
  ss.width_px = settings.width_px;
  ss.height_px = settings.height_px;
  ss.render_seed = settings.render_seed;
  ss.mavlink_url = "udpin://127.0.0.1:" + std::to_string(m.mavlink_port);
  ss.cruise_speed_m_s = base.reference.cruise_speed_m_s;
  ss.interrupt = &stop_sitl;
  // SIGINT reaches the SITL through its once-a-second status callback.
  ss.progress = [&](const std::string&) {
    if (settings.interrupt != nullptr && settings.interrupt->load()) stop_sitl.store(true);
  };

  pipeline::PipelineConfig config = base;
  config.lock_step = false;
  config.has_goal = true;
  config.goal_world_m = world.goal_m;  // the SITL's local NED is the world's FLU turned (frames.hpp)

  std::unique_ptr<pipeline::FrameSource> receiver = settings.make_rtp_source();
  const std::string url = "udpout://127.0.0.1:" + std::to_string(m.mavlink_port);
  autopilot::MavlinkVehicle vehicle(mavlink::open_link(url), url, m.link, config);

  demo::WorldFlight out;
  out.time_limit_s = sitl_time_limit_s(ss);
  SitlResult result;
  std::string sitl_error;
  std::thread sitl([&] {
    try {
      result = run_sitl(ss);
    } catch (const std::exception& e) {
      sitl_error = e.what();
    }
    receiver->stop();  // the flight is over (judged, interrupted or failed): the video ends
  });
  try {
    out.run = pipeline::run_pipeline(config, pipeline::PipelineParts{*receiver, &vehicle, {}});
  } catch (...) {
    stop_sitl.store(true);
    sitl.join();
    throw;
  }
  stop_sitl.store(true);  // the pipeline ended first (an error): end the flight
  sitl.join();

  out.outcome = result.outcome;
  if (!sitl_error.empty()) {
    out.error = "sitl: " + sitl_error;
  } else if (!result.error.empty()) {
    out.error = "sitl: " + result.error;
  } else if (out.run.error) {
    out.error = out.run.error->stage + ": " + out.run.error->what;
  } else if (!out.run.source_end.ok) {
    out.error = out.run.source_end.message;
  } else if (!result.judged && !result.interrupted) {
    out.error = "sitl: the flight ended before it was judged";
  }
  return out;
}

}  // namespace tgboa::sitl
