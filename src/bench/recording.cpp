#include "tgboa/bench/recording.hpp"

#include <chrono>
#include <stdexcept>

#include "tgboa/ingest/video_file_writer.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::bench {

scene::ObstacleScene make_scene(const SceneSpec& s) {
  return scene::ObstacleScene::moving(s.width_px, s.height_px, s.obstacles, s.max_speed_px_per_frame, s.seed);
}

double make_recording(const std::string& path, const SceneSpec& spec) {
  const auto t0 = std::chrono::steady_clock::now();
  ingest::VideoFileWriter::Settings settings;
  settings.width_px = spec.width_px;
  settings.height_px = spec.height_px;
  settings.fps = spec.fps;
  ingest::VideoFileWriter writer = ingest::VideoFileWriter::open(path, settings);
  scene::ObstacleScene scene = make_scene(spec);
  cv::Mat frame;
  const std::int64_t period_ns = 1'000'000'000 / spec.fps;
  for (std::uint64_t i = 0; i < spec.frames; ++i) {
    scene.render(i, frame);
    if (!writer.push(vision::gray_view_of(frame), static_cast<std::int64_t>(i) * period_ns)) break;
  }
  const ingest::Status st = writer.finish();
  if (!st.ok) throw std::runtime_error(st.message);
  if (writer.frames() != spec.frames) throw std::runtime_error("recording " + path + ": the encoder stopped early");
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace tgboa::bench
