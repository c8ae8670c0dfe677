#pragma once
// Settings of a closed-loop flight through a world (tgboa demo): the
// vehicle's size for collisions, what counts as reaching the goal, the time
// limit, the camera rate and the annotated camera video.

#include "tgboa/core/config_error.hpp"
#include "tgboa/core/params.hpp"

namespace tgboa::demo {

struct DemoParams {
  double drone_radius_m = 0.25;
  double goal_radius_m = 1.0;
  double time_limit_s = 0.0;
  double fps_hz = 90.0;
  int video_every_frames = 3;
  double video_max_s = 60.0;

  template <class V>
  void visit(V& v) {
    v.real("drone_radius_m", drone_radius_m, {0.01, 10.0}, "m",
           "The vehicle is a sphere of this radius for collisions (F-450: 0.25 m)");
    v.real("goal_radius_m", goal_radius_m, {0.01, 100.0}, "m", "Success: within this distance of the goal f_B");
    v.real("time_limit_s", time_limit_s, {0.0, 86400.0}, "s",
           "Simulated time limit of one flight; 0: 3 x the straight-line time at cruise speed + 20 s");
    v.real("fps_hz", fps_hz, {1.0, 1000.0}, "Hz", "Camera frame rate (frames are rendered from the current pose)");
    v.integer("video_every_frames", video_every_frames, {1, 1000}, "frames",
              "Annotated camera video (--out): one of every this many frames");
    v.real("video_max_s", video_max_s, {0.0, 86400.0}, "s", "Annotated camera video: at most this much flight");
  }
  void validate() const {}
};

}  // namespace tgboa::demo
