#pragma once
// Shared helpers of the ingest tests: free UDP ports, hard deadlines so no
// test can hang, and frames that carry their own index in the pixels (so the
// receiver can tell which frame it got even through a lossy codec).

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tgboa/bench/udp_port.hpp"
#include "support/synthetic_frames.hpp"
#include "tgboa/core/gray_view.hpp"
#include "tgboa/vision/region_grid.hpp"

namespace tgboa::ingest::testing {

// Under ThreadSanitizer the uninstrumented encoder and decoder threads run
// through TSan's interceptors and manage only a few frames a second on two
// cores, so the rate-dependent expectations (>= 99% of a 90 fps stream, stop
// within 200 ms) do not hold there. The TSan run exercises the same threads
// for races and checks every frame that does arrive; the normal run checks
// throughput and timing.
#if defined(__SANITIZE_THREAD__)
inline constexpr bool kUnderTsan = true;
#else
inline constexpr bool kUnderTsan = false;
#endif

// Under ASan (+UBSan) every stage runs a few times slower: on the two shared
// cores a live 90 fps stream then finds no free slot now and then.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kUnderAsan = true;
#else
inline constexpr bool kUnderAsan = false;
#endif

// Frames that must arrive of `sent`: `fraction` of them, none under TSan.
inline std::size_t required_frames(int sent, double fraction) {
  if (kUnderTsan) return 0;
  return static_cast<std::size_t>(fraction * sent + 0.999);
}

// required_frames for a live pipeline behind a relay: under ASan the decoder
// and the relay run several times slower, and on the two shared cores the
// live path then drops many frames at the appsink (docs/testing.md), so the
// fraction is halved there; every frame that arrives is still checked.
inline std::size_t rate_required(int sent, double fraction) {
  return required_frames(sent, kUnderAsan ? fraction / 2 : fraction);
}

// A bound on a reaction time: as given, or 1 s under TSan.
template <class Duration>
inline std::chrono::nanoseconds reaction_bound(Duration normal) {
  return kUnderTsan ? std::chrono::nanoseconds(std::chrono::seconds(1)) : std::chrono::nanoseconds(normal);
}

// A UDP port that was free a moment ago (bench::free_udp_port: below the
// kernel's ephemeral range, so no other process's client socket takes it).
inline int free_udp_port() { return bench::free_udp_port(); }

// Kills the whole test binary if a test outlives `limit`: the last line of
// defence against a hang (each test also stops its sources itself).
class HardDeadline {
 public:
  HardDeadline(std::chrono::seconds limit, std::string what) : what_(std::move(what)) {
    thread_ = std::thread([this, limit] {
      std::unique_lock lock(mutex_);
      if (!cv_.wait_for(lock, limit, [this] { return done_; })) {
        std::fprintf(stderr, "HARD DEADLINE: %s did not finish in %lld s\n", what_.c_str(),
                     static_cast<long long>(limit.count()));
        std::_Exit(3);
      }
    });
  }
  HardDeadline(const HardDeadline&) = delete;
  HardDeadline& operator=(const HardDeadline&) = delete;
  ~HardDeadline() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }

 private:
  std::string what_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread thread_;
};

// Calls stop() on `source` after `delay`, unless disarmed first.
template <class Source>
class StopAfter {
 public:
  StopAfter(Source& source, std::chrono::milliseconds delay) {
    thread_ = std::thread([this, &source, delay] {
      std::unique_lock lock(mutex_);
      if (!cv_.wait_for(lock, delay, [this] { return disarmed_; })) source.stop();
    });
  }
  StopAfter(const StopAfter&) = delete;
  StopAfter& operator=(const StopAfter&) = delete;
  ~StopAfter() {
    {
      std::lock_guard lock(mutex_);
      disarmed_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool disarmed_ = false;
  std::thread thread_;
};

// Eight blocks along the top edge hold the frame index in binary; the
// synthetic background has one bright object in the central region R1.
inline constexpr int kBits = 8;
inline constexpr int kBlockW = 80;
inline constexpr int kBlockH = 60;
inline constexpr int kDark = 40;
inline constexpr int kBright = 210;

inline std::vector<cv::Mat> indexed_frames(int count, int width_px = 640, int height_px = 480) {
  const vision::RegionGrid grid(width_px, height_px, 4, 4);
  std::vector<cv::Mat> bases;
  for (std::uint32_t seed = 1; seed <= 4; ++seed) bases.push_back(tgboa::testing::frame_with_objects_in(grid, {1}, seed));
  std::vector<cv::Mat> frames;
  frames.reserve(static_cast<std::size_t>(count));
  const int block_w = width_px * kBlockW / 640;
  const int block_h = height_px * kBlockH / 480;
  for (int i = 0; i < count; ++i) {
    cv::Mat f = bases[static_cast<std::size_t>(i) % bases.size()].clone();
    for (int b = 0; b < kBits; ++b) {
      const int level = ((i >> b) & 1) != 0 ? kBright : kDark;
      f(cv::Rect(b * block_w, 0, block_w, block_h)).setTo(level);
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

// Mean over every second pixel of every second row: enough for block levels,
// and cheap enough that a callback keeps up at 90 fps even under TSan.
inline double mean_of(const core::GrayView& v, int x0, int y0, int w, int h) {
  std::uint64_t sum = 0;
  std::uint64_t n = 0;
  for (int y = y0; y < y0 + h; y += 2) {
    const std::uint8_t* row = v.row(y);
    for (int x = x0; x < x0 + w; x += 2) {
      sum += row[x];
      ++n;
    }
  }
  return n == 0 ? 0.0 : static_cast<double>(sum) / static_cast<double>(n);
}

// The index written by indexed_frames(), or -1 when a block is ambiguous.
inline int decode_index(const core::GrayView& v) {
  const int block_w = v.width_px * kBlockW / 640;
  const int block_h = v.height_px * kBlockH / 480;
  const int inset = block_w / 8;
  int index = 0;
  for (int b = 0; b < kBits; ++b) {
    const double m = mean_of(v, b * block_w + inset, inset, block_w - 2 * inset, block_h - 2 * inset);
    if (m > 160) {
      index |= 1 << b;
    } else if (m > 90) {
      return -1;
    }
  }
  return index;
}

// Mean luma of the central region's object (inset like FrameStyle) and of an empty region.
inline double object_mean(const core::GrayView& v) {
  return mean_of(v, v.width_px / 4 + 20, v.height_px / 4 + 20, v.width_px / 2 - 40, v.height_px / 2 - 40);
}
inline double background_mean(const core::GrayView& v) {
  return mean_of(v, 10, v.height_px * 3 / 4 + 10, v.width_px / 4 - 20, v.height_px / 4 - 20);
}

}  // namespace tgboa::ingest::testing
