#include "tgboa/demo/world_frame_source.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "tgboa/core/clock.hpp"
#include "tgboa/core/pacer.hpp"
#include "tgboa/ingest/rtp_sender.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::demo {

WorldView::WorldView(const world::World& world, const plan::CameraParams& camera, int width_px, int height_px,
                     const world::RenderParams& render, const DemoParams& demo, double time_limit_s,
                     std::uint32_t seed, CameraVideo* video, const std::atomic<bool>* interrupt, RegionTruth* truth)
    : world_(&world),
      camera_(camera, width_px, height_px, render, seed),
      judge_(world, demo.drone_radius_m, demo.goal_radius_m, time_limit_s),
      video_(video),
      interrupt_(interrupt),
      truth_(truth),
      video_every_(demo.video_every_frames),
      video_max_s_(demo.video_max_s),
      period_ns_(static_cast<std::int64_t>(std::llround(1e9 / demo.fps_hz))),
      body_mount_(render.camera_mount == world::CameraMount::kBody) {
  distance_m_.store(judge_.distance_to_goal_m());
}

bool WorldView::observe(std::uint64_t k, const pipeline::VehicleSnapshot& v) {
  if (interrupt_ != nullptr && interrupt_->load(std::memory_order_relaxed)) return false;
  if (judge_.update(v.t_s, v.p_world_m)) {
    distance_m_.store(judge_.distance_to_goal_m(), std::memory_order_relaxed);
    return false;
  }
  distance_m_.store(judge_.distance_to_goal_m(), std::memory_order_relaxed);
  region_.store(v.region, std::memory_order_relaxed);
  mode_.store(static_cast<int>(v.mode), std::memory_order_relaxed);
  world::CameraPose pose;
  pose.p_world_m = v.p_world_m;
  pose.euler_rad = v.euler_rad;
  // The view's turn rates, for the natural style's motion blur: the Euler
  // angles' change since the last frame (small angles between frames).
  if (has_last_ && v.t_s > last_t_s_) pose.rates_rad_s = (v.euler_rad - last_euler_rad_) / (v.t_s - last_t_s_);
  has_last_ = true;
  last_t_s_ = v.t_s;
  last_euler_rad_ = v.euler_rad;
  camera_.render(*world_, pose, k, frame_);
  camera_roll_rad_ = body_mount_ ? v.euler_rad.x() : 0.0;
  camera_pitch_rad_ = body_mount_ ? v.euler_rad.y() : 0.0;
  if (truth_ != nullptr) truth_->add_frame(pts_ns(k), camera_.truth_mask(), camera_.truth_labels());
  if (video_ != nullptr && k % static_cast<std::uint64_t>(video_every_) == 0 && v.t_s <= video_max_s_) {
    video_->add(frame_, v, judge_.distance_to_goal_m(), static_cast<std::int64_t>(k) * period_ns_);
  }
  return true;
}

std::string WorldView::progress() const {
  const auto mode = static_cast<pipeline::FlightMode>(mode_.load(std::memory_order_relaxed));
  return fmt::format("goal {:.1f} m  R{} {}", distance_m_.load(std::memory_order_relaxed),
                     region_.load(std::memory_order_relaxed), pipeline::to_string(mode));
}

pipeline::SourceEnd WorldFrameSource::run(pipeline::FrameSink& sink) {
  pipeline::VehicleSnapshot v = feedback_.latest();
  for (std::uint64_t k = 0;; ++k) {
    if (k > 0) {
      // Frame k shows the world from where the vehicle is once every earlier
      // frame is settled: the plan of frame k-1 applied (or, had ingest
      // rejected it, from the state the last plan left).
      while (!feedback_.wait_settled(k, std::chrono::milliseconds(50), v)) {
        if (stop_.load(std::memory_order_relaxed)) return {true, false, "stopped"};
        if (feedback_.closed()) return {false, false, "world camera: the control thread ended early"};
      }
    }
    if (stop_.load(std::memory_order_relaxed)) return {true, false, "stopped"};
    if (!view_.observe(k, v)) return {true, true, "flight over: " + view_.judge().outcome().end_reason()};
    pipeline::SourceFrame frame;
    frame.y = vision::gray_view_of(view_.frame());
    frame.pts_ns = view_.pts_ns(k);
    frame.arrival_ns = core::monotonic_ns();
    frame.has_camera_attitude = true;
    frame.camera_roll_rad = view_.camera_roll_rad();
    frame.camera_pitch_rad = view_.camera_pitch_rad();
    frames_.fetch_add(1, std::memory_order_relaxed);
    if (!sink.on_frame(frame)) return {true, false, "stopped by the pipeline"};
  }
}

pipeline::SourceStats WorldFrameSource::stats() const noexcept {
  pipeline::SourceStats s;
  s.frames = frames_.load(std::memory_order_relaxed);
  return s;
}

std::string WorldStreamer::run(const std::function<void()>& on_done) {
  ingest::RtpSender sender = ingest::RtpSender::open(sender_);
  core::Pacer pacer(sender_.fps);
  const std::int64_t period_ns = pacer.period_ns();
  std::string error;
  for (std::uint64_t k = 0; !stop_.load(std::memory_order_relaxed); ++k) {
    const pipeline::VehicleSnapshot v = feedback_.latest();
    if (!view_.observe(k, v)) break;
    if (!sender.push(vision::gray_view_of(view_.frame()), static_cast<std::int64_t>(k) * period_ns)) {
      error = "world streamer: the RTP sender failed";
      break;
    }
    frames_.fetch_add(1, std::memory_order_relaxed);
    (void)pacer.wait_next();
  }
  const ingest::Status st = sender.finish();
  if (error.empty() && !st.ok) error = st.message;
  on_done();
  return error;
}

}  // namespace tgboa::demo
