#include "tgboa/pipeline/pipeline.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "tgboa/core/clock.hpp"
#include "tgboa/core/spsc_ring.hpp"
#include "tgboa/pipeline/frame_slot.hpp"
#include "tgboa/pipeline/goal_planner.hpp"
#include "tgboa/pipeline/plan_message.hpp"
#include "tgboa/pipeline/simulated_vehicle.hpp"
#include "tgboa/plan/camera_model.hpp"
#include "tgboa/plan/trajectory_planner.hpp"
#include "tgboa/vision/otsu.hpp"
#include "tgboa/vision/prefilter.hpp"

namespace tgboa::pipeline {

namespace {

using Ring = core::SpscRing<SlotIndex>;
constexpr auto kPopTimeout = std::chrono::milliseconds(50);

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
  Shared(const PipelineConfig& c, FrameSource& src, Vehicle& v)
      : config(c),
        source(src),
        vehicle(v),
        pool(static_cast<std::size_t>(c.pipeline.pool_frames)),
        free_slots(pool.size(), core::FullPolicy::kBlock),
        to_binarize(pool.size() + 1, c.lock_step ? core::FullPolicy::kBlock : core::FullPolicy::kDropNewest),
        to_label(pool.size() + 1, c.lock_step ? core::FullPolicy::kBlock : core::FullPolicy::kDropNewest),
        to_correlate(pool.size() + 1, c.lock_step ? core::FullPolicy::kBlock : core::FullPolicy::kDropNewest),
        to_plan(pool.size() + 1, c.lock_step ? core::FullPolicy::kBlock : core::FullPolicy::kDropNewest),
        mailbox(static_cast<std::size_t>(c.pipeline.mailbox_capacity),
                c.lock_step ? core::FullPolicy::kBlock : core::FullPolicy::kDropNewest) {}

  const PipelineConfig& config;
  FrameSource& source;
  Vehicle& vehicle;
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

  // Any thread: the first failure wins; every failure stops the run (the
  // source returns from run(), waits on the feedback end, stages return at
  // their next ring timeout).
  void fail(const char* stage, const char* what) noexcept {
    {
      std::lock_guard lock(error_mutex);
      if (!error) {
        try {
          error = RunError{stage, (what != nullptr && *what != '\0') ? what : "unknown error"};
        } catch (...) {
          // Out of memory while recording the message: the abort below still stops the run.
        }
      }
    }
    stop_all();
  }
  void stop_all() noexcept {
    abort.store(true, std::memory_order_relaxed);
    source.stop();
    try {
      vehicle.feedback().close();
    } catch (...) {
      // close() locks a mutex; a failure to lock cannot be acted on here, and
      // every waiter also polls the abort flag.
    }
  }

  std::mutex error_mutex;
  std::optional<RunError> error;
  const std::vector<FrameObserver*>* observers = nullptr;
};

// Runs a stage's body; an exception is the run's failure, never std::terminate.
template <class Body>
void guarded(Shared& s, const char* stage, Body&& body) noexcept {
  try {
    body();
  } catch (const std::exception& e) {
    s.fail(stage, e.what());
  } catch (...) {
    s.fail(stage, "non-standard exception");
  }
}

// The ingest thread's sink: copies the luma plane into a free slot.
class IngestSink final : public FrameSink {
 public:
  IngestSink(Shared& s, bool live) : s_(s), live_(live) {}

  bool on_frame(const SourceFrame& f) noexcept override {
    if (s_.abort.load(std::memory_order_relaxed)) return false;
    const std::uint64_t seq = s_.frames_in.fetch_add(1, std::memory_order_relaxed);
    // A frame with fewer pixels than grid cells has no regions: bad input of
    // a live stream, counted and skipped; the stream goes on. In lock-step the
    // frame is settled at once, so a closed-loop source never waits for it.
    if (f.y.empty() || f.y.width_px < s_.config.vision.grid_cols || f.y.height_px < s_.config.vision.grid_rows ||
        f.y.stride_bytes < f.y.width_px) {
      s_.rejected.fetch_add(1, std::memory_order_relaxed);
      if (!live_) settle_unplanned();
      return !s_.abort.load(std::memory_order_relaxed);
    }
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
    slot.has_attitude = false;
    if (s_.config.vision.horizon == vision::Horizon::kAttitude) {
      slot.has_attitude = true;
      if (f.has_camera_attitude) {
        slot.attitude = vision::CameraAttitude{f.camera_roll_rad, f.camera_pitch_rad};
      } else {
        // A stream does not carry the attitude: the vehicle's at the
        // capture (the sender's stamp moved onto this host's monotonic
        // clock), else at the arrival, as well as the vehicle knows it.
        std::int64_t capture_ns = f.arrival_ns;
        if (f.has_capture_time) {
          const std::int64_t age_ns = core::realtime_ns() - f.capture_unix_ns;
          if (age_ns >= 0) capture_ns = core::monotonic_ns() - age_ns;
        }
        slot.attitude = vehicle_attitude(capture_ns);
      }
    }
    slot.t = FrameTimes{};
    slot.t.arrival_ns = f.arrival_ns;
    slot.t.ingested_ns = core::monotonic_ns();
    s_.to_binarize.push(idx, s_.keep_waiting());
    return !s_.abort.load(std::memory_order_relaxed);
  }

 private:
  vision::CameraAttitude vehicle_attitude(std::int64_t t_ns) noexcept {
    try {
      const Eigen::Vector2d rp = s_.vehicle.roll_pitch_at(t_ns);
      return vision::CameraAttitude{rp.x(), rp.y()};
    } catch (const std::system_error& e) {
      s_.fail("ingest", e.what());
      return {};
    }
  }

  void settle_unplanned() noexcept {
    try {
      s_.vehicle.feedback().settle_unplanned();
    } catch (const std::system_error& e) {
      s_.fail("ingest", e.what());
    }
  }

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
  // Aiming at the goal needs the vehicle's pose; without a goal the paper's open-loop plan is flown.
  const bool aim = s.config.has_goal;
  const std::vector<FrameObserver*>& observers = *s.observers;
  std::optional<VehicleSnapshot> vehicle;
  stage_loop(s, s.to_plan, nullptr, [&](FrameSlot& slot, SlotIndex idx) {
    const int w = slot.gray.width_px();
    const int h = slot.gray.height_px();
    // Both of this frame's size: rebuilt together when the size changes.
    plan::TrajectoryPlanner& planner = cache.planner(w, h);
    const vision::RegionGrid& grid = cache.grid(w, h);
    if (aim) vehicle = s.vehicle.feedback().latest();
    const GoalPlanner::Decision d = goal_planner.update(slot.occupancy, planner, grid, vehicle, slot.pts_ns);

    PlanMessage msg;
    msg.seq = slot.seq;
    msg.pts_ns = slot.pts_ns;
    msg.flown_region = d.flown_region;
    msg.switched = d.switched;
    msg.restart = d.restart;
    msg.escape = d.escape;
    msg.plan = d.plan;
    msg.arrival_ns = slot.t.arrival_ns;
    msg.has_capture_time = slot.has_capture_time;
    msg.capture_unix_ns = slot.capture_unix_ns;
    msg.width_px = w;
    msg.height_px = h;
    msg.region_count = slot.occupancy.region_count;
    for (int i = 0; i < msg.region_count; ++i) {
      if (slot.occupancy.is_free(i)) msg.free_bits[static_cast<std::size_t>(i / 64)] |= std::uint64_t{1} << (i % 64);
    }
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
    r.free_bits = msg.free_bits;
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
    // Before the slot goes back: the pixels are only ours until then.
    const core::GrayView gray = slot.gray.view();
    for (FrameObserver* o : observers) o->on_frame_image(r, gray);
    s.free_slots.push(idx, s.keep_waiting());
    for (FrameObserver* o : observers) o->on_frame(r);
  });
  PlanMessage end;
  end.end_of_stream = true;
  s.mailbox.push_wait(end, s.keep_waiting());
}


// The stage threads of one run: joined on every path out of run_pipeline();
// on an early exit (an exception in the main thread) the run is stopped first.
class StageThreads {
 public:
  explicit StageThreads(Shared& s) : s_(s) {}
  StageThreads(const StageThreads&) = delete;
  StageThreads& operator=(const StageThreads&) = delete;
  ~StageThreads() {
    if (!threads_.empty()) {
      s_.stop_all();
      join();
    }
  }
  template <class Body>
  void start(const char* stage, Body&& body, int nice = 0) {
    threads_.emplace_back([this, stage, nice, b = std::forward<Body>(body)]() mutable {
      if (nice != 0) (void)::setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), nice);
      guarded(s_, stage, b);
    });
  }
  void join() noexcept {
    for (std::thread& t : threads_) t.join();
    threads_.clear();
  }

 private:
  Shared& s_;
  std::vector<std::thread> threads_;
};

}  // namespace

RunResult run_pipeline(const PipelineConfig& config, FrameSource& source) {
  SimulatedVehicle vehicle(config);
  return run_pipeline(config, PipelineParts{source, &vehicle, {}});
}

RunResult run_pipeline(const PipelineConfig& config, const PipelineParts& parts) {
  std::optional<SimulatedVehicle> own_vehicle;
  if (parts.vehicle == nullptr) own_vehicle.emplace(config);
  Vehicle& vehicle = parts.vehicle != nullptr ? *parts.vehicle : *own_vehicle;
  FrameSource& source = parts.source;

  RunResult result;
  result.source = source.describe();
  result.vehicle = vehicle.describe();
  result.lock_step = config.lock_step;

  TelemetryWriter telemetry(config.telemetry, static_cast<std::size_t>(config.pipeline.telemetry_queue_capacity));
  auto plan_producer = telemetry.make_producer();
  auto control_producer = telemetry.make_producer();

  Shared s(config, source, vehicle);
  s.observers = &parts.observers;
  for (FrameSlot& slot : s.pool) slot.reserve(config.pipeline.max_width_px, config.pipeline.max_height_px);
  for (SlotIndex i = 0; i < s.pool.size(); ++i) s.free_slots.push(i, s.keep_waiting());
  PlanInbox inbox(s.mailbox, s.abort);

  vision::Binarizer binarizer(config.vision, plan::horizon_camera(config.camera));
  binarizer.reserve(config.pipeline.max_width_px, config.pipeline.max_height_px);
  vision::RegionCorrelator correlator(config.vision);
  correlator.reserve(config.pipeline.max_width_px, config.pipeline.max_height_px);

  telemetry.start([&s, &source, &vehicle] {
    const SourceStats st = source.stats();
    const std::string note = source.progress_note();
    const std::string vehicle_note = vehicle.progress_note();
    return "dropped " + std::to_string(s.dropped_no_slot.load()) + "  decoder errors " +
           std::to_string(st.decoder_errors) + "  lost packets " + std::to_string(st.packets_lost) +
           (note.empty() ? "" : "  " + note) + (vehicle_note.empty() ? "" : "  " + vehicle_note);
  });
  const std::int64_t t0 = core::monotonic_ns();
  const double cpu0 = core::process_cpu_s();

  {
    StageThreads threads(s);
    // A lock-step file replay is as fast as the decoder lets it be: its
    // threads come first when both want a core (the stages still get every
    // core the decoder leaves, and backpressure waits for them).
    const int nice = (config.lock_step && !source.live()) ? config.pipeline.lock_step_stage_nice : 0;
    threads.start("binarize", [&] {
      stage_loop(s, s.to_binarize, &s.to_label, [&](FrameSlot& slot, SlotIndex) {
        // The decision alone: the label stage thresholds the frame as it
        // extracts runs, so no mask is written and read back in between.
        slot.vision_gray = vision::prefiltered(config.vision.prefilter, slot.gray.view(), slot.filtered);
        slot.decision =
            binarizer.decide(slot.vision_gray, slot.row_bounds, slot.has_attitude ? &slot.attitude : nullptr);
        slot.threshold = slot.decision.threshold;
        slot.t.binarized_ns = core::monotonic_ns();
      });
    }, nice);
    threads.start("label", [&] {
      stage_loop(s, s.to_label, &s.to_correlate, [&](FrameSlot& slot, SlotIndex) {
        slot.components = slot.labeller.process(slot.vision_gray, slot.decision);
        slot.t.labelled_ns = core::monotonic_ns();
      });
    }, nice);
    threads.start("correlate", [&] {
      GridCache cache(config.vision, config.plan, config.camera);
      stage_loop(s, s.to_correlate, &s.to_plan, [&](FrameSlot& slot, SlotIndex) {
        correlator.process(slot.components, cache.grid(slot.gray.width_px(), slot.gray.height_px()), slot.occupancy);
        slot.t.correlated_ns = core::monotonic_ns();
      });
    }, nice);
    threads.start("plan", [&] { plan_thread(s, *plan_producer); }, nice);
    threads.start("vehicle", [&] {
      vehicle.fly(inbox, control_producer.get());
      // The plan stream ended (or the run stops): no more state will come.
      vehicle.feedback().close();
    });

    // The ingest stage runs on this thread: the source calls the sink.
    IngestSink sink(s, !config.lock_step && source.live());
    guarded(s, "source", [&] { result.source_end = source.run(sink); });
    {
      std::lock_guard lock(s.error_mutex);
      if (s.error && s.error->stage == "source") result.source_end = SourceEnd{false, false, s.error->what};
    }
    s.to_binarize.push_wait(kEndOfStream, s.keep_waiting());
    threads.join();
  }
  result.wall_s = static_cast<double>(core::monotonic_ns() - t0) / 1e9;
  result.cpu_s = core::process_cpu_s() - cpu0;
  telemetry.finish();
  vehicle.feedback().close();

  result.error = s.error;
  if (result.error && result.source_end.ok && !result.source_end.end_of_stream) {
    result.source_end.message = "stopped: " + result.error->stage + " failed";
  }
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
  vehicle.report(result.control);
  return result;
}

}  // namespace tgboa::pipeline
