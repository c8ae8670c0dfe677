// tgboa_bench_allocs FILE [--warmup N] [--config FILE]
// The allocation figures of `tgboa bench`, measured in a process of their
// own because they need a counting allocator, which the tgboa executable must
// not carry: this binary links tgboa_alloc_counter (src/bench/alloc_counter.cpp,
// global operator new counted) and, outside sanitizer builds, interposes
// malloc (every library's heap use, GStreamer and libav included).
// It replays FILE through run_pipeline() in lock-step (no JSONL), then runs
// the stock path on it, and counts allocations per frame after N warm-up
// frames. Prints one JSON object on stdout; exit 2 on bad arguments.

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>

#include "tgboa/app/profile.hpp"
#include "tgboa/bench/alloc_counter.hpp"
#include "tgboa/bench/pipeline_runs.hpp"
#include "tgboa/bench/stock_path.hpp"
#include "tgboa/core/config_error.hpp"
#include "tgboa/sources/video_frame_source.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define TGBOA_COUNT_MALLOC 0
#else
#define TGBOA_COUNT_MALLOC 1
#endif

namespace {
std::atomic<std::uint64_t> g_mallocs{0};
}  // namespace

#if TGBOA_COUNT_MALLOC
// glibc's own entry points, so the wrappers need no dlsym (which allocates).
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t align, std::size_t size);
void __libc_free(void* p);

void* malloc(std::size_t size) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void free(void* p) noexcept { __libc_free(p); }
void* memalign(std::size_t align, std::size_t size) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(align, size);
}
void* aligned_alloc(std::size_t align, std::size_t size) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(align, size);
}
int posix_memalign(void** out, std::size_t align, std::size_t size) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  void* p = __libc_memalign(align, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}  // extern "C"
#endif

namespace {

using namespace tgboa;

struct Snapshot {
  std::uint64_t news = 0;
  std::uint64_t mallocs = 0;
  static Snapshot now() noexcept {
    return {bench::allocation_count(), g_mallocs.load(std::memory_order_relaxed)};
  }
};

// Counts allocations between frame `warmup` and the last frame, all threads.
struct Window {
  std::uint64_t warmup = 0;
  Snapshot start, end;
  std::uint64_t first = 0, last = 0;
  bool started = false;
  void on_frame(std::uint64_t i) noexcept {
    if (i == warmup) {
      start = Snapshot::now();
      first = i;
      started = true;
    } else if (started) {
      end = Snapshot::now();
      last = i;
    }
  }
  [[nodiscard]] nlohmann::json json(const char* what) const {
    const std::uint64_t frames = last > first ? last - first : 0;
    const auto per = [frames](std::uint64_t n) {
      return frames ? nlohmann::json(static_cast<double>(n) / static_cast<double>(frames)) : nlohmann::json(nullptr);
    };
    return {{"what", what},
            {"frames_counted", frames},
            {"warmup_frames", warmup},
            {"operator_new_per_frame", per(end.news - start.news)},
            {"malloc_per_frame", TGBOA_COUNT_MALLOC ? per(end.mallocs - start.mallocs) : nlohmann::json(nullptr)}};
  }
};

// Wraps the pipeline's sink: marks the window on the ingest thread, then forwards.
class CountingSink final : public pipeline::FrameSink {
 public:
  CountingSink(pipeline::FrameSink& inner, Window& window) : inner_(inner), window_(window) {}
  bool on_frame(const pipeline::SourceFrame& f) noexcept override {
    window_.on_frame(n_++);
    return inner_.on_frame(f);
  }

 private:
  pipeline::FrameSink& inner_;
  Window& window_;
  std::uint64_t n_ = 0;
};

class CountingSource final : public pipeline::FrameSource {
 public:
  CountingSource(pipeline::FrameSource& inner, Window& window) : inner_(inner), window_(window) {}
  pipeline::SourceEnd run(pipeline::FrameSink& sink) override {
    CountingSink counting(sink, window_);
    return inner_.run(counting);
  }
  void stop() noexcept override { inner_.stop(); }
  [[nodiscard]] bool live() const noexcept override { return inner_.live(); }
  [[nodiscard]] pipeline::SourceStats stats() const noexcept override { return inner_.stats(); }
  [[nodiscard]] std::string describe() const override { return inner_.describe(); }

 private:
  pipeline::FrameSource& inner_;
  Window& window_;
};

int usage(const char* why) {
  std::fprintf(stderr, "tgboa_bench_allocs: %s (usage: tgboa_bench_allocs FILE [--warmup N] [--config FILE])\n", why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string file, config;
  std::uint64_t warmup = 100;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--warmup" && i + 1 < argc) {
      warmup = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--config" && i + 1 < argc) {
      config = argv[++i];
    } else if (!a.empty() && a[0] != '-' && file.empty()) {
      file = a;
    } else {
      return usage(("unexpected argument " + a).c_str());
    }
  }
  if (file.empty()) return usage("no FILE");
  try {
    const app::Profile profile = app::load_profile(config);
    Window ours;
    ours.warmup = warmup;
    {
      sources::VideoFrameSource video(ingest::VideoSource::open_file(file, false, profile.ingest), false, 1);
      CountingSource source(video, ours);
      const pipeline::RunResult r =
          pipeline::run_pipeline(bench::bench_config(app::pipeline_config(profile, true), true, ""), source);
      if (r.error) throw std::runtime_error(r.error->stage + ": " + r.error->what);
      if (!r.source_end.ok) throw std::runtime_error(r.source_end.message);
    }
    Window stock;
    stock.warmup = warmup;
    bench::StockOptions opt;
    opt.check_against_our_kernels = false;
    opt.expected_frames = 1 << 20;
    opt.after_frame = [&stock](std::uint64_t seq) { stock.on_frame(seq); };
    (void)bench::run_stock_path(file, {profile.vision, profile.camera, profile.plan}, opt);
    const nlohmann::json j = {
        {"pipeline", ours.json("run_pipeline lock-step replay of the file (no JSONL), all threads of the process")},
        {"stock", stock.json("stock path loop (decode to BGR, cvtColor, threshold, CC, countNonZero)")},
        {"malloc_counted", TGBOA_COUNT_MALLOC != 0},
        {"source", "tgboa_bench_allocs (src/bench/alloc_counter.cpp + malloc interposition)"}};
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  } catch (const core::ConfigError& e) {
    return usage(e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tgboa_bench_allocs: error: %s\n", e.what());
    return 1;
  }
}
