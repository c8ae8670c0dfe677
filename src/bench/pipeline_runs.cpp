#include "tgboa/bench/pipeline_runs.hpp"

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "tgboa/core/pacer.hpp"
#include "tgboa/ingest/rtp_sender.hpp"
#include "tgboa/sources/video_frame_source.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::bench {

namespace {

// A failed run stops the bench: its figures would describe a partial run.
void throw_if_failed(const PipelineRun& run) {
  if (run.result.error) {
    throw std::runtime_error(run.name + ": the pipeline failed in " + run.result.error->stage + ": " +
                             run.result.error->what);
  }
}

}  // namespace

pipeline::PipelineConfig bench_config(const pipeline::PipelineConfig& base, bool lock_step, const std::string& jsonl) {
  pipeline::PipelineConfig c = base;
  c.lock_step = lock_step;
  c.telemetry.jsonl_path = jsonl;
  c.telemetry.progress = false;
  return c;
}

PipelineRun run_replay(const std::string& name, const std::string& file, bool paced, const RunSetup& setup,
                       const std::string& jsonl, std::uint64_t expected_frames) {
  // Paced: the appsink syncs to the file's timestamps (90 fps) and the source
  // says live, so the pipeline runs as it would behind a camera.
  sources::VideoFrameSource source(ingest::VideoSource::open_file(file, paced, setup.ingest), /*live=*/paced, 1);
  FrameCollector collector(expected_frames);
  PipelineRun run;
  run.name = name;
  run.result = pipeline::run_pipeline(bench_config(setup.config, /*lock_step=*/!paced, jsonl),
                                      pipeline::PipelineParts{source, nullptr, {&collector}});
  throw_if_failed(run);
  run.frames = collector.frames();
  return run;
}

PipelineRun run_rtp_loopback(const std::string& name, const SceneSpec& spec, int port, const RunSetup& setup,
                             const std::string& jsonl, pipeline::Vehicle* vehicle) {
  ingest::IngestParams ingest = setup.ingest;
  ingest.codec = ingest::Codec::kH264;
  ingest.bind_address = "127.0.0.1";
  sources::VideoFrameSource source(ingest::VideoSource::open_rtp(port, ingest), /*live=*/true, 1);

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
      core::Pacer pacer(spec.fps);
      for (std::uint64_t i = 0; i < spec.frames && !abort.load(); ++i) {
        scene.render(i, frame);
        if (!sender.push(vision::gray_view_of(frame), static_cast<std::int64_t>(i) * pacer.period_ns())) break;
        (void)pacer.wait_next();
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
  FrameCollector collector(spec.frames);
  PipelineRun run;
  run.name = name;
  try {
    run.result = pipeline::run_pipeline(bench_config(setup.config, /*lock_step=*/false, jsonl),
                                        pipeline::PipelineParts{source, vehicle, {&collector}});
  } catch (...) {
    abort.store(true);
    sender_thread.join();
    throw;
  }
  sender_thread.join();
  if (!sender_error.empty()) throw std::runtime_error("RTP sender: " + sender_error);
  throw_if_failed(run);
  run.frames = collector.frames();
  return run;
}

}  // namespace tgboa::bench
