#pragma once
// Camera frames of a simulated world, rendered from the vehicle's own pose,
// for the closed loop of tgboa demo. Two transports share one WorldView
// (render, referee, record):
//
// - WorldFrameSource: in-process, lock-step (the default). Frame k is
//   rendered once the plan of frame k-1 has been applied, from the state at
//   that instant (VehicleFeedback::wait_settled): a deterministic one-frame
//   camera latency, so the same world and seed give the same flight, and a
//   flight runs as fast as the pipeline (thousands of frames per second).
// - WorldStreamer: real time over RTP. A thread renders at fps_hz from the
//   newest published pose and sends through ingest::RtpSender (x264) to
//   127.0.0.1, where the live pipeline receives it like a drone's stream.
//
// Both stop when the FlightJudge says the flight is over (goal, collision,
// time limit) and then report its outcome.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "tgboa/demo/camera_video.hpp"
#include "tgboa/demo/demo_params.hpp"
#include "tgboa/demo/flight_judge.hpp"
#include "tgboa/demo/region_truth.hpp"
#include "tgboa/ingest/rtp_sender_params.hpp"
#include "tgboa/pipeline/frame_source.hpp"
#include "tgboa/pipeline/vehicle_feedback.hpp"
#include "tgboa/plan/plan_params.hpp"
#include "tgboa/world/render_params.hpp"
#include "tgboa/world/world.hpp"
#include "tgboa/world/world_camera.hpp"

namespace tgboa::demo {

// What one camera sample does: referee the pose, render the frame, record it.
// Single-threaded (the rendering thread).
class WorldView {
 public:
  // truth, when given, receives every rendered frame's truth mask and
  // labels (region_truth.hpp), stamped with pts_ns(k).
  WorldView(const world::World& world, const plan::CameraParams& camera, int width_px, int height_px,
            const world::RenderParams& render, const DemoParams& demo, double time_limit_s, std::uint32_t seed,
            CameraVideo* video, const std::atomic<bool>* interrupt = nullptr, RegionTruth* truth = nullptr);

  // Frame k from pose v; false when the flight is over or interrupted
  // (SIGINT: *interrupt set); nothing is rendered then.
  bool observe(std::uint64_t k, const pipeline::VehicleSnapshot& v);
  [[nodiscard]] const cv::Mat& frame() const noexcept { return frame_; }
  // The last frame's camera roll and pitch against level (rad): the body's
  // with render.camera_mount: body, none with a gimbal.
  [[nodiscard]] double camera_roll_rad() const noexcept { return camera_roll_rad_; }
  [[nodiscard]] double camera_pitch_rad() const noexcept { return camera_pitch_rad_; }
  // The presentation time of frame k: k camera periods.
  [[nodiscard]] std::int64_t pts_ns(std::uint64_t k) const noexcept { return static_cast<std::int64_t>(k) * period_ns_; }
  [[nodiscard]] const FlightJudge& judge() const noexcept { return judge_; }
  // Any thread: a short "goal 12.3 m  R7 flying" text for progress lines.
  [[nodiscard]] std::string progress() const;

 private:
  const world::World* world_;
  world::WorldCamera camera_;
  FlightJudge judge_;
  CameraVideo* video_;
  const std::atomic<bool>* interrupt_;
  RegionTruth* truth_;
  int video_every_;
  double video_max_s_;
  std::int64_t period_ns_;
  cv::Mat frame_;
  bool body_mount_;
  double camera_roll_rad_ = 0.0;
  double camera_pitch_rad_ = 0.0;
  bool has_last_ = false;
  double last_t_s_ = 0.0;
  Eigen::Vector3d last_euler_rad_ = Eigen::Vector3d::Zero();
  std::atomic<double> distance_m_{0.0};
  std::atomic<int> region_{0};
  std::atomic<int> mode_{0};
};

class WorldFrameSource final : public pipeline::FrameSource {
 public:
  WorldFrameSource(WorldView& view, pipeline::VehicleFeedback& feedback) : view_(view), feedback_(feedback) {}

  pipeline::SourceEnd run(pipeline::FrameSink& sink) override;
  void stop() noexcept override { stop_.store(true, std::memory_order_relaxed); }
  [[nodiscard]] bool live() const noexcept override { return false; }
  [[nodiscard]] pipeline::SourceStats stats() const noexcept override;
  [[nodiscard]] std::string describe() const override { return "world camera (direct, lock-step)"; }
  [[nodiscard]] std::string progress_note() const override { return view_.progress(); }

 private:
  WorldView& view_;
  pipeline::VehicleFeedback& feedback_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> frames_{0};
};

class WorldStreamer {
 public:
  WorldStreamer(WorldView& view, const pipeline::VehicleFeedback& feedback, const ingest::RtpSenderParams& sender)
      : view_(view), feedback_(feedback), sender_(sender) {}

  // The streaming thread: paced at sender.fps on absolute deadlines until the
  // flight is over or stop(); then on_done() (e.g. stop the receiver).
  // Returns the sender's error text, "" when fine.
  std::string run(const std::function<void()>& on_done);
  // Any thread.
  void stop() noexcept { stop_.store(true, std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t frames_sent() const noexcept { return frames_.load(std::memory_order_relaxed); }

 private:
  WorldView& view_;
  const pipeline::VehicleFeedback& feedback_;
  ingest::RtpSenderParams sender_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> frames_{0};
};

}  // namespace tgboa::demo
