#include "bench_runs.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>

#include "tgboa/ingest/rtp_sender.hpp"
#include "tgboa/ingest/video_file_writer.hpp"
#include "tgboa/scene/obstacle_scene.hpp"
#include "tgboa/vision/gray_view_of.hpp"
#include "video_frame_source.hpp"

namespace tgboa::app::bench {

namespace {

scene::ObstacleScene make_scene(const SceneSpec& s) {
  return scene::ObstacleScene::moving(s.width_px, s.height_px, s.obstacles, s.max_speed_px_per_frame, s.seed);
}

PipelineRun finish_run(const std::string& name, pipeline::RunResult result, const std::string& jsonl) {
  PipelineRun run;
  run.name = name;
  run.result = std::move(result);
  if (!jsonl.empty()) run.frames = read_frames_jsonl(jsonl);
  return run;
}

}  // namespace

double process_cpu_s() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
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

pipeline::PipelineConfig bench_config(const Profile& p, bool lock_step, const std::string& jsonl) {
  pipeline::PipelineConfig c = pipeline_config(p, lock_step);
  c.telemetry.jsonl_path = jsonl;
  c.telemetry.progress = false;
  return c;
}

PipelineRun run_replay(const std::string& name, const std::string& file, bool paced, const Profile& profile,
                       const std::string& jsonl) {
  // Paced: the appsink syncs to the file's timestamps (90 fps) and the source
  // says live, so the pipeline runs as it would behind a camera.
  VideoFrameSource source(ingest::VideoSource::open_file(file, paced, profile.ingest), /*live=*/paced, 1);
  return finish_run(name, pipeline::run_pipeline(bench_config(profile, /*lock_step=*/!paced, jsonl), source), jsonl);
}

PipelineRun run_rtp_loopback(const std::string& name, const SceneSpec& spec, int port, const Profile& profile,
                             const std::string& jsonl) {
  ingest::IngestParams ingest = profile.ingest;
  ingest.codec = ingest::Codec::kH264;
  ingest.bind_address = "127.0.0.1";
  VideoFrameSource source(ingest::VideoSource::open_rtp(port, ingest), /*live=*/true, 1);

  ingest::RtpSenderParams sp;
  sp.codec = ingest::Codec::kH264;
  sp.host = "127.0.0.1";
  sp.port = port;
  sp.width_px = spec.width_px;
  sp.height_px = spec.height_px;
  sp.fps = spec.fps;
  ingest::RtpSender sender = ingest::RtpSender::open(sp);

  std::string sender_error;
  std::atomic<bool> abort{false};
  // The sender thread: renders frame i, sends it, sleeps to the next absolute
  // deadline; when done (or on failure) it stops the receiver.
  std::thread sender_thread([&] {
    try {
      // Let run_pipeline() start its threads and set the receiver PLAYING
      // first, so frame 0 does not carry the start-up in its latency.
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      scene::ObstacleScene scene = make_scene(spec);
      cv::Mat frame;
      const auto period = std::chrono::nanoseconds(1'000'000'000 / spec.fps);
      auto next = std::chrono::steady_clock::now();
      for (std::uint64_t i = 0; i < spec.frames && !abort.load(); ++i) {
        scene.render(i, frame);
        if (!sender.push(vision::gray_view_of(frame), static_cast<std::int64_t>(i) * period.count())) break;
        next += period;
        std::this_thread::sleep_until(next);
      }
      const ingest::Status st = sender.finish();
      if (!st.ok) sender_error = st.message;
    } catch (const std::exception& e) {
      sender_error = e.what();
    }
    // The last frames are in flight for a few ms; then the receiver stops.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    source.stop();
  });
  pipeline::RunResult result;
  try {
    result = pipeline::run_pipeline(bench_config(profile, /*lock_step=*/false, jsonl), source);
  } catch (...) {
    abort.store(true);
    sender_thread.join();
    throw;
  }
  sender_thread.join();
  if (!sender_error.empty()) throw std::runtime_error("RTP sender: " + sender_error);
  return finish_run(name, std::move(result), jsonl);
}

std::vector<PipelineFrame> read_frames_jsonl(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::vector<PipelineFrame> frames;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (!j.is_discarded() && j.contains("event")) continue;  // a flight event line, not a frame
    if (j.is_discarded() || !j.contains("latency_us")) {
      throw std::runtime_error(path + ":" + std::to_string(n) + ": not a frame record");
    }
    PipelineFrame f;
    f.seq = j.at("seq").get<std::uint64_t>();
    const auto& l = j.at("latency_us");
    f.ingest_us = l.at("ingest").get<double>();
    f.binarize_us = l.at("binarize").get<double>();
    f.label_us = l.at("label").get<double>();
    f.correlate_us = l.at("correlate").get<double>();
    f.plan_us = l.at("plan").get<double>();
    f.total_us = l.at("total").get<double>();
    if (j.contains("capture_to_plan_us")) f.capture_to_plan_us = j.at("capture_to_plan_us").get<double>();
    for (const auto& id : j.at("free")) {
      const int i = id.get<int>() - 1;
      if (i >= 0 && i < vision::kMaxRegions) f.free[static_cast<std::size_t>(i / 64)] |= std::uint64_t{1} << (i % 64);
    }
    frames.push_back(f);
  }
  return frames;
}

int free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) throw std::runtime_error("socket() failed");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    ::close(fd);
    throw std::runtime_error("cannot find a free UDP port on 127.0.0.1");
  }
  ::close(fd);
  return ntohs(addr.sin_port);
}

}  // namespace tgboa::app::bench
