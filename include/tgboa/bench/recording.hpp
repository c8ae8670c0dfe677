#pragma once
// What `tgboa bench` records and replays: a seeded scene of moving obstacles
// (scene::ObstacleScene::moving), encoded to H.264 Matroska like the live
// sender encodes it.
//
// Threading: make_recording() runs on the caller's thread (GStreamer encodes
// on its own); make_scene() is a plain factory, any thread.

#include <cstdint>
#include <string>

#include "tgboa/scene/obstacle_scene.hpp"

namespace tgboa::bench {

struct SceneSpec {
  int width_px = 640;
  int height_px = 480;
  int fps = 90;
  std::uint64_t frames = 5400;
  std::uint32_t seed = 1;
  int obstacles = 6;
  double max_speed_px_per_frame = 3.0;
};

[[nodiscard]] scene::ObstacleScene make_scene(const SceneSpec& spec);

// Encodes the scene into an H.264 Matroska file (ingest::VideoFileWriter).
// Returns the encoding wall time in seconds; throws std::runtime_error.
double make_recording(const std::string& path, const SceneSpec& spec);

}  // namespace tgboa::bench
