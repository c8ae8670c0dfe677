#pragma once
// Helpers shared by the live-pipeline tests (live_pipeline_test.cpp,
// fault_test.cpp): free sets of a layout, JSONL reading, the test pipeline
// configuration, and a paced layout stream whose frames carry their index in
// the RFC 6051 capture stamp (frame i stamped base + i ms).

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <thread>
#include <vector>

#include "tgboa/core/clock.hpp"
#include "tgboa/core/pacer.hpp"
#include "tgboa/ingest/ntp_time.hpp"
#include "tgboa/ingest/rtp_sender.hpp"
#include "tgboa/pipeline/pipeline.hpp"
#include "tgboa/scene/obstacle_scene.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::testing {

inline const std::vector<std::vector<int>> kLayouts = {{1, 9, 10, 11, 12, 13}, {2, 9, 10, 11, 12, 13}, {1, 8}};
inline constexpr int kFramesPerLayout = 30;

inline std::vector<int> free_of(const std::vector<int>& blocked) {
  std::vector<int> free;
  for (int id = 1; id <= 13; ++id) {
    if (std::find(blocked.begin(), blocked.end(), id) == blocked.end()) free.push_back(id);
  }
  return free;
}

// The frame records of a JSONL file; flight event lines ({"event": "stale", ...},
// written when the link goes quiet, e.g. after the sender stopped) are skipped.
inline std::vector<nlohmann::json> read_jsonl(const std::string& path) {
  std::vector<nlohmann::json> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    nlohmann::json j = nlohmann::json::parse(line);
    if (!j.contains("event")) out.push_back(std::move(j));
  }
  return out;
}

inline pipeline::PipelineConfig config_for(const std::string& dir, bool lock_step) {
  pipeline::PipelineConfig c;
  c.pipeline.realtime_priority = 0;
  c.pipeline.lock_memory = false;
  c.pipeline.max_width_px = 640;
  c.pipeline.max_height_px = 480;
  c.telemetry.jsonl_path = dir + "/frames.jsonl";
  c.telemetry.progress = false;
  c.lock_step = lock_step;
  return c;
}

// Milliseconds since the Unix epoch, as the base of the capture stamps.
inline std::int64_t stamp_base_unix_ns() { return core::realtime_ns() / 1'000'000 * 1'000'000; }

// The sent index a JSONL record's capture stamp names (-1 without a stamp).
inline std::int64_t stamped_index(const nlohmann::json& j, std::int64_t base_unix_ns) {
  if (!j.contains("capture_unix_ns")) return -1;
  return (j["capture_unix_ns"].get<std::int64_t>() - base_unix_ns) / 1'000'000;
}

// Streams frames [first, first + count) of `scene` through `sender` at 90 fps
// (paced from now), frame i stamped base + i ms. Returns the frames pushed.
inline int stream_layouts(ingest::RtpSender& sender, scene::ObstacleScene& scene, int first, int count,
                          std::int64_t base_unix_ns, std::int64_t period_ns = 11'111'111) {
  cv::Mat f;
  core::Pacer pacer = core::Pacer::from_period_ns(period_ns);
  int pushed = 0;
  for (int i = first; i < first + count; ++i) {
    scene.render(static_cast<std::uint64_t>(i), f);
    if (!sender.push(vision::gray_view_of(f), (i - first) * period_ns,
                     ingest::unix_to_ntp_ns(base_unix_ns + i * 1'000'000LL))) {
      break;
    }
    ++pushed;
    (void)pacer.wait_next();
  }
  return pushed;
}

}  // namespace tgboa::testing
