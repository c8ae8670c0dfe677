#pragma once
// One world flown the way a companion computer flies a real vehicle
// (`tgboa demo --transport mavlink`): the SITL (run_sitl) simulates the
// autopilot, renders the camera from its pose and streams it over RTP; the
// live pipeline receives that video and its MAVLink vehicle drives the SITL
// with setpoints. Both run in this process, on real sockets on 127.0.0.1
// (RTP and MAVLink over UDP), exactly the traffic of `tgboa sitl` beside
// `tgboa live --mavlink` (tools/demo --mavlink runs them as two processes).
// The SITL enters OFFBOARD by itself (--auto-offboard), as a pilot would.
//
// Called from the main thread; starts the SITL's threads and the
// pipeline's, and returns when all have ended.
#include "tgboa/autopilot/mavlink_params.hpp"
#include "tgboa/demo/demo_runner.hpp"
#include "tgboa/sitl/autopilot_params.hpp"

namespace tgboa::sitl {

struct MavlinkFlightSettings {
  autopilot::MavlinkParams link;  // tgboa's side
  AutopilotParams autopilot;      // the SITL's side (auto_offboard is forced on)
  int rtp_port = 0;               // the video, 127.0.0.1 (settings.make_rtp_source binds it)
  int mavlink_port = 0;           // the SITL listens here (udpin), tgboa sends there (udpout)
};

// The outcome is the SITL's referee's. Throws std::runtime_error (or
// core::ConfigError) when a link cannot be opened (nothing has started then).
[[nodiscard]] demo::WorldFlight fly_world_mavlink(const world::World& world, const demo::FlightSettings& settings,
                                                  const MavlinkFlightSettings& mavlink);

}  // namespace tgboa::sitl
