#include "tgboa/pipeline/pipeline.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <time.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "tgboa/core/clock.hpp"
#include "tgboa/core/spsc_ring.hpp"
#include "tgboa/flight/closed_loop.hpp"
#include "tgboa/pipeline/control_loop.hpp"
#include "tgboa/pipeline/frame_slot.hpp"
#include "tgboa/pipeline/goal_planner.hpp"
#include "tgboa/pipeline/plan_message.hpp"
#include "tgboa/plan/trajectory_planner.hpp"
#include "tgboa/vision/otsu.hpp"

namespace tgboa::pipeline {

namespace {

using Ring = core::SpscRing<SlotIndex>;
constexpr auto kPopTimeout = std::chrono::milliseconds(50);

double process_cpu_s() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
}

// The region grid (and for the plan stage the planner) of the current frame
// size; rebuilt, with one allocation, only when the size changes.
class GridCache {
 public:
  GridCache(const vision::VisionParams& vision, const plan::PlanParams& plan, const plan::CameraParams& camera)
      : vision_(vision), plan_(plan), camera_(camera) {}
  const vision::RegionGrid& grid(int width_px, int height_px) {
    if (!grid_ || grid_->width_px() != width_px || grid_->height_px() != height_px) {
      // Built aside first, so a rejected size leaves the cache as it was.
      auto grid = std::make_unique<vision::RegionGrid>(width_px, height_px, vision_.grid_rows, vision_.grid_cols);
      planner_.reset();
      grid_ = std::move(grid);
    }
    return *grid_;
  }
  plan::TrajectoryPlanner& planner(int width_px, int height_px) {
    const vision::RegionGrid& g = grid(width_px, height_px);
    if (!planner_) planner_ = std::make_unique<plan::TrajectoryPlanner>(plan_, camera_, g);
    return *planner_;
  }

 private:
  vision::VisionParams vision_;
  plan::PlanParams plan_;
  plan::CameraParams camera_;
  std::unique_ptr<vision::RegionGrid> grid_;
  std::unique_ptr<plan::TrajectoryPlanner> planner_;
};

// Everything the threads share. Rings are created before any thread starts.
struct Shared {
  explicit Shared(const PipelineConfig& c)
      : config(c),
        pool(static_cast<std::size_t>(c.pipeline.pool_frames)),
        free_slots(pool.size(), core::FullPolicy::kBlock),
        to_binarize(pool.size() + 1, c.lock_step ? core::FullPolicy::kBlock : core::FullPolicy::kDropNewest),
        to_label(pool.size() + 1, c.lock_step ? core::FullPolicy::kBlock : core::FullPolicy::kDropNewest),
        to_correlate(pool.size() + 1, c.lock_step ? core::FullPolicy::kBlock : core::FullPolicy::kDropNewest),
        to_plan(pool.size() + 1, c.lock_step ? core::FullPolicy::kBlock : core::FullPolicy::kDropNewest),
        mailbox(static_cast<std::size_t>(c.pipeline.mailbox_capacity),
                c.lock_step ? core::FullPolicy::kBlock : core::FullPolicy::kDropNewest) {}

  const PipelineConfig& config;
  std::vector<FrameSlot> pool;
  // Slot ownership travels: free_slots (plan -> ingest), then down the chain.
  // Every chain ring holds the whole pool plus the end marker, so it cannot
  // overflow; the declared policy only matters if that invariant broke.
  Ring free_slots;
  Ring to_binarize;
  Ring to_label;
  Ring to_correlate;
  Ring to_plan;
  // Latest-value mailbox: the controller drains it every step and keeps the
  // newest plan. Live: a full mailbox (controller stalled for a whole
  // capacity of frames) drops the new plan and counts it.
  core::SpscRing<PlanMessage> mailbox;
  std::atomic<bool> abort{false};
  std::atomic<std::uint64_t> frames_in{0};
  std::atomic<std::uint64_t> dropped_no_slot{0};
  std::atomic<std::uint64_t> frames_planned{0};
  std::atomic<std::uint64_t> resized{0};
  std::atomic<std::uint64_t> rejected{0};

  auto keep_waiting() const {
    return [this] { return !abort.load(std::memory_order_relaxed); };
  }
};

// The ingest thread's sink: copies the luma plane into a free slot.
class IngestSink final : public FrameSink {
 public:
  IngestSink(Shared& s, bool live) : s_(s), live_(live) {}

  bool on_frame(const SourceFrame& f) noexcept override {
    // A frame with fewer pixels than grid cells has no regions (RegionGrid
    // would throw in a stage thread): counted and skipped, the stream goes on.
    if (f.y.empty() || f.y.width_px < s_.config.vision.grid_cols || f.y.height_px < s_.config.vision.grid_rows ||
        f.y.stride_bytes < f.y.width_px) {
      s_.rejected.fetch_add(1, std::memory_order_relaxed);
      return !s_.abort.load(std::memory_order_relaxed);
    }
    const std::uint64_t seq = s_.frames_in.fetch_add(1, std::memory_order_relaxed);
    SlotIndex idx = 0;
    if (live_) {
      if (!s_.free_slots.try_pop(idx)) {
        s_.dropped_no_slot.fetch_add(1, std::memory_order_relaxed);
        return true;
      }
    } else {
      while (!s_.free_slots.pop(idx, kPopTimeout)) {
        if (s_.abort.load(std::memory_order_relaxed)) return false;
      }
    }
    FrameSlot& slot = s_.pool[idx];
    if (!slot.gray.fits(f.y.width_px, f.y.height_px)) {
      // A frame larger than reserved: one allocation now, none after.
      s_.resized.fetch_add(1, std::memory_order_relaxed);
      slot.reserve(f.y.width_px, f.y.height_px);
    }
    slot.gray.reshape(f.y.width_px, f.y.height_px);
    for (int y = 0; y < f.y.height_px; ++y) {
      std::memcpy(slot.gray.row(y), f.y.row(y), static_cast<std::size_t>(f.y.width_px));
    }
    slot.seq = seq;
    slot.pts_ns = f.pts_ns;
    slot.has_capture_time = f.has_capture_time;
    slot.capture_unix_ns = f.capture_unix_ns;
    slot.t = FrameTimes{};
    slot.t.arrival_ns = f.arrival_ns;
    slot.t.ingested_ns = core::monotonic_ns();
    s_.to_binarize.push(idx, s_.keep_waiting());
    return !s_.abort.load(std::memory_order_relaxed);
  }

 private:
  Shared& s_;
  bool live_;
};

// Runs `work(slot)` on every slot popped from `in`, forwarding to `out`,
// until the end marker, which is forwarded too.
template <class Work>
void stage_loop(Shared& s, Ring& in, Ring* out, Work&& work) {
  for (;;) {
    SlotIndex idx = 0;
    if (!in.pop(idx, kPopTimeout)) {
      if (s.abort.load(std::memory_order_relaxed)) return;
      continue;
    }
    if (idx == kEndOfStream) {
      if (out != nullptr) out->push_wait(kEndOfStream, s.keep_waiting());
      return;
    }
    work(s.pool[idx], idx);
    if (out != nullptr) out->push(idx, s.keep_waiting());
  }
}

void plan_thread(Shared& s, TelemetryWriter::Producer& telemetry) {
  GridCache cache(s.config.vision, s.config.plan, s.config.camera);
  GoalPlanner goal_planner(s.config.pipeline, s.config.plan, s.config.forced_region, s.config.goal_world_m);
  // Aiming at the goal needs the vehicle's pose; without feedback the paper's open-loop plan is flown.
  const bool aim = s.config.has_goal && s.config.feedback != nullptr;
  std::optional<VehicleSnapshot> vehicle;
  stage_loop(s, s.to_plan, nullptr, [&](FrameSlot& slot, SlotIndex idx) {
    const int w = slot.gray.width_px();
    const int h = slot.gray.height_px();
    // Both of this frame's size: rebuilt together when the size changes.
    plan::TrajectoryPlanner& planner = cache.planner(w, h);
    const vision::RegionGrid& grid = cache.grid(w, h);
    if (aim) vehicle = s.config.feedback->latest();
    const GoalPlanner::Decision d = goal_planner.update(slot.occupancy, planner, grid, vehicle, slot.pts_ns);

    PlanMessage msg;
    msg.seq = slot.seq;
    msg.pts_ns = slot.pts_ns;
    msg.flown_region = d.flown_region;
    msg.switched = d.switched;
    msg.restart = d.restart;
    msg.escape = d.escape;
    msg.plan = d.plan;
    s.mailbox.push(msg, s.keep_waiting());
    slot.t.planned_ns = core::monotonic_ns();
    s.frames_planned.fetch_add(1, std::memory_order_relaxed);

    FrameRecord r;
    r.seq = slot.seq;
    r.pts_ns = slot.pts_ns;
    r.width_px = w;
    r.height_px = h;
    r.threshold = slot.threshold;
    r.objects = slot.occupancy.kept_objects;
    r.region_count = slot.occupancy.region_count;
    for (int i = 0; i < r.region_count; ++i) {
      if (slot.occupancy.is_free(i)) r.free_bits[static_cast<std::size_t>(i / 64)] |= std::uint64_t{1} << (i % 64);
    }
    r.selected = d.selected_region;
    r.flown = d.flown_region;
    r.switched = d.switched;
    r.t = slot.t;
    if (slot.has_capture_time) {
      r.has_capture_time = true;
      r.capture_unix_ns = slot.capture_unix_ns;
      r.capture_to_plan_ns = core::realtime_ns() - slot.capture_unix_ns;
    }
    telemetry.emit(r);
    s.free_slots.push(idx, s.keep_waiting());
  });
  PlanMessage end;
  end.end_of_stream = true;
  s.mailbox.push_wait(end, s.keep_waiting());
}

void try_realtime(const PipelineParams& p, ControlStats& stats) {
  std::string note;
  if (p.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      stats.memory_locked = true;
    } else {
      note += std::string("mlockall not permitted (") + std::strerror(errno) + ")";
    }
  }
  if (p.realtime_priority > 0) {
    sched_param sp{};
    sp.sched_priority = p.realtime_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc == 0) {
      stats.realtime_scheduling = true;
    } else {
      note += std::string(note.empty() ? "" : "; ") + "SCHED_FIFO not permitted (" + std::strerror(rc) + ")";
    }
  }
  stats.scheduling_note = note;
}

void add_ns(timespec& ts, std::int64_t ns) {
  ts.tv_nsec += static_cast<long>(ns % 1'000'000'000);
  ts.tv_sec += static_cast<time_t>(ns / 1'000'000'000);
  if (ts.tv_nsec >= 1'000'000'000) {
    ts.tv_nsec -= 1'000'000'000;
    ++ts.tv_sec;
  }
}

std::int64_t to_ns(const timespec& ts) { return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec; }

VehicleSnapshot snapshot_of(const ControlLoop& loop) noexcept {
  const flight::ClosedLoop& c = loop.closed_loop();
  VehicleSnapshot v;
  v.t_s = c.time_s();
  v.p_world_m = c.state().position_m();
  v.v_world_m_s = c.state().velocity_m_s();
  v.euler_rad = c.state().euler_rad();
  v.mode = loop.mode();
  v.region = loop.flown_region();
  return v;
}

// Live: absolute-deadline loop at control_rate_hz. Simulated time is wall
// time since start; a late wake-up is followed by immediate catch-up steps
// (the next deadline is already due), so physics never drifts from real time.
void control_thread_live(Shared& s, ControlLoop& loop, ControlStats& stats) {
  try_realtime(s.config.pipeline, stats);
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / s.config.pipeline.control_rate_hz));
  const auto stale_ns = static_cast<std::int64_t>(s.config.pipeline.stale_timeout_ms * 1e6);
  const auto failsafe_ns = static_cast<std::int64_t>(s.config.pipeline.failsafe_timeout_ms * 1e6);
  const bool land = s.config.pipeline.failsafe == FailsafeAction::kLand;
  timespec deadline{};
  clock_gettime(CLOCK_MONOTONIC, &deadline);
  std::int64_t last_plan_ns = to_ns(deadline);
  bool had_plan = false;
  for (;;) {
    add_ns(deadline, period_ns);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
    }
    const std::int64_t now = core::monotonic_ns();
    const std::int64_t lateness = now - to_ns(deadline);
    stats.wake_lateness.record_ns(lateness);
    if (lateness > period_ns) ++stats.overruns;

    PlanMessage msg;
    bool fresh = false;
    bool end = false;
    PlanMessage newest;
    while (s.mailbox.try_pop(msg)) {
      if (msg.end_of_stream) {
        end = true;
        break;
      }
      if (fresh) ++stats.plans_superseded;
      newest = msg;
      fresh = true;
      ++stats.plans_received;
    }
    if (fresh) {
      loop.apply(newest);
      last_plan_ns = now;
      had_plan = true;
    } else if (had_plan && now - last_plan_ns > failsafe_ns && loop.mode() != FlightMode::kFailsafe) {
      loop.mark_failsafe(land, s.config.pipeline.land_speed_m_s);
      ++stats.failsafe_activations;
    } else if (had_plan && now - last_plan_ns > stale_ns && loop.mode() != FlightMode::kStale &&
               loop.mode() != FlightMode::kFailsafe) {
      loop.mark_stale();
      ++stats.stale_periods;
    }
    loop.step();
    if (s.config.feedback != nullptr) s.config.feedback->publish(snapshot_of(loop));
    if (end || s.abort.load(std::memory_order_relaxed)) return;
  }
}

// Lock-step: each plan is applied at its frame's PTS (relative to the first
// frame); the physics is stepped up to that instant first. No clock is read,
// so the flight is a pure function of the frames.
void control_thread_lock_step(Shared& s, ControlLoop& loop, ControlStats& stats) {
  bool first = true;
  std::int64_t pts0 = 0;
  const double step_s = loop.closed_loop().step_s();
  for (;;) {
    PlanMessage msg;
    if (!s.mailbox.pop(msg, kPopTimeout)) {
      if (s.abort.load(std::memory_order_relaxed)) return;
      continue;
    }
    if (msg.end_of_stream) return;
    ++stats.plans_received;
    if (first) {
      pts0 = msg.pts_ns;
      first = false;
    }
    const double t_frame_s = static_cast<double>(msg.pts_ns - pts0) / 1e9;
    while (loop.closed_loop().time_s() + 0.5 * step_s <= t_frame_s) loop.step();
    loop.apply(msg);
    if (s.config.feedback != nullptr) {
      VehicleSnapshot v = snapshot_of(loop);
      v.applied_seq = msg.seq;
      s.config.feedback->publish_applied(v);
    }
  }
}

}  // namespace

RunResult run_pipeline(const PipelineConfig& config, FrameSource& source) {
  RunResult result;
  result.source = source.describe();
  result.lock_step = config.lock_step;

  TelemetryWriter telemetry(config.telemetry, static_cast<std::size_t>(config.pipeline.telemetry_queue_capacity));
  auto plan_producer = telemetry.make_producer();
  auto control_producer = telemetry.make_producer();

  Shared s(config);
  for (FrameSlot& slot : s.pool) slot.reserve(config.pipeline.max_width_px, config.pipeline.max_height_px);
  for (SlotIndex i = 0; i < s.pool.size(); ++i) s.free_slots.push(i, s.keep_waiting());

  flight::ClosedLoop closed_loop(config.vehicle, config.simulation, config.control, config.reference);
  ControlLoop control(closed_loop, config.pipeline.control_record_every, control_producer.get());
  ControlStats& cstats = result.control;

  vision::Binarizer binarizer(config.vision);
  vision::RegionCorrelator correlator(config.vision);
  correlator.reserve(config.pipeline.max_width_px, config.pipeline.max_height_px);

  telemetry.start([&s, &source] {
    const SourceStats st = source.stats();
    const std::string note = source.progress_note();
    return "dropped " + std::to_string(s.dropped_no_slot.load()) + "  decoder errors " +
           std::to_string(st.decoder_errors) + "  lost packets " + std::to_string(st.packets_lost) +
           (note.empty() ? "" : "  " + note);
  });
  const std::int64_t t0 = core::monotonic_ns();
  const double cpu0 = process_cpu_s();

  std::thread binarize_t([&] {
    stage_loop(s, s.to_binarize, &s.to_label, [&](FrameSlot& slot, SlotIndex) {
      slot.threshold = binarizer.process(slot.gray.view(), slot.mask);
      slot.t.binarized_ns = core::monotonic_ns();
    });
  });
  std::thread label_t([&] {
    stage_loop(s, s.to_label, &s.to_correlate, [&](FrameSlot& slot, SlotIndex) {
      slot.components = slot.labeller.process(slot.mask.view());
      slot.t.labelled_ns = core::monotonic_ns();
    });
  });
  std::thread correlate_t([&] {
    GridCache cache(config.vision, config.plan, config.camera);
    stage_loop(s, s.to_correlate, &s.to_plan, [&](FrameSlot& slot, SlotIndex) {
      correlator.process(slot.components, cache.grid(slot.gray.width_px(), slot.gray.height_px()), slot.occupancy);
      slot.t.correlated_ns = core::monotonic_ns();
    });
  });
  std::thread plan_t([&] { plan_thread(s, *plan_producer); });
  std::thread control_t([&] {
    if (config.lock_step) {
      control_thread_lock_step(s, control, cstats);
    } else {
      control_thread_live(s, control, cstats);
    }
    if (config.feedback != nullptr) config.feedback->close();
  });

  // The ingest stage runs on this thread: the source calls the sink.
  IngestSink sink(s, !config.lock_step && source.live());
  result.source_end = source.run(sink);
  s.to_binarize.push_wait(kEndOfStream, s.keep_waiting());

  binarize_t.join();
  label_t.join();
  correlate_t.join();
  plan_t.join();
  control_t.join();
  result.wall_s = static_cast<double>(core::monotonic_ns() - t0) / 1e9;
  result.cpu_s = process_cpu_s() - cpu0;
  telemetry.finish();

  result.source_stats = source.stats();
  result.frames_in = s.frames_in.load();
  result.dropped_no_slot = s.dropped_no_slot.load();
  result.frames_planned = s.frames_planned.load();
  result.resized_buffers = s.resized.load();
  result.rejected_frames = s.rejected.load();
  result.to_binarize = {s.to_binarize.pushed(), s.to_binarize.dropped()};
  result.to_label = {s.to_label.pushed(), s.to_label.dropped()};
  result.to_correlate = {s.to_correlate.pushed(), s.to_correlate.dropped()};
  result.to_plan = {s.to_plan.pushed(), s.to_plan.dropped()};
  result.mailbox = {s.mailbox.pushed(), s.mailbox.dropped()};
  result.telemetry = telemetry.aggregates();
  cstats.steps = control.steps();
  cstats.replans = control.replans();
  cstats.escapes = control.escapes();
  cstats.landed_by_failsafe = control.landed_by_failsafe();
  cstats.saturated_steps = control.saturated_steps();
  cstats.peak_tilt_rad = control.peak_tilt_rad();
  cstats.simulated_s = closed_loop.time_s();
  cstats.final_state = closed_loop.state();
  cstats.final_mode = to_string(control.mode());
  cstats.final_region = control.flown_region();
  cstats.diverged = closed_loop.diverged();
  return result;
}

}  // namespace tgboa::pipeline
