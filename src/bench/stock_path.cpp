#include "tgboa/bench/stock_path.hpp"

#include <fmt/format.h>

#include <chrono>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "elapsed.hpp"
#include "tgboa/core/clock.hpp"
#include "tgboa/ingest/bgr_file_decoder.hpp"
#include "tgboa/plan/frame_analyzer.hpp"
#include "tgboa/vision/gray_view_of.hpp"
#include "tgboa/vision/region_grid.hpp"

namespace tgboa::bench {

namespace {

using detail::since_ns;

}  // namespace

StockRun run_stock_path(const std::string& file, const StockParams& params, const StockOptions& options) {
  using Clock = std::chrono::steady_clock;
  const vision::VisionParams& vp = params.vision;
  ingest::BgrFileDecoder decoder = ingest::BgrFileDecoder::open(file);
  plan::FrameAnalyzer analyzer(vp, params.camera, params.plan);
  StockChain chain(vp);

  StockRun run;
  run.frames.reserve(options.expected_frames);
  double check_s = 0.0;
  cv::Mat gray;
  std::unique_ptr<vision::RegionGrid> grid;

  const double cpu0 = core::process_cpu_s();
  const Clock::time_point start = Clock::now();
  for (;;) {
    ingest::BgrFileDecoder::Frame f;
    ingest::Status status;
    const Clock::time_point t0 = Clock::now();
    if (!decoder.next(f, status)) {
      if (!status.ok) throw std::runtime_error(status.message);
      break;
    }
    const Clock::time_point t1 = Clock::now();
    // The decoder's buffer, wrapped without a copy, as a user would with cv::Mat(h, w, CV_8UC3, data, step).
    const cv::Mat bgr(f.height_px, f.width_px, CV_8UC3, const_cast<std::uint8_t*>(f.data),
                      static_cast<std::size_t>(f.stride_bytes));
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    const Clock::time_point t2 = Clock::now();
    if (!grid || grid->width_px() != f.width_px || grid->height_px() != f.height_px) {
      grid = std::make_unique<vision::RegionGrid>(f.width_px, f.height_px, vp.grid_rows, vp.grid_cols);
    }
    StockStepTimes steps;
    const int threshold = chain.run(gray, *grid, &steps);

    StockFrame sf;
    sf.seq = f.seq;
    sf.decode_ns = since_ns(t0, t1);
    sf.cvt_ns = since_ns(t1, t2);
    sf.threshold_ns = steps.threshold_ns;
    sf.cc_ns = steps.cc_ns;
    sf.count_ns = steps.count_ns;
    sf.threshold = threshold;
    sf.free = chain.free_bits();

    if (options.check_against_our_kernels) {
      const Clock::time_point c0 = Clock::now();
      // Untimed: our kernels on the same gray image must give the same answer.
      const plan::FrameAnalysis& a = analyzer.analyze(vision::gray_view_of(gray));
      sf.ours_vision_us = a.timing_us.binarize + a.timing_us.label + a.timing_us.correlate;
      sf.ours_chain_us = sf.ours_vision_us + a.timing_us.plan;
      const std::vector<int>& counts = chain.counts();
      std::string why;
      if (a.threshold != threshold) why = fmt::format("threshold {} vs OpenCV {}", a.threshold, threshold);
      for (int i = 0; why.empty() && i < grid->region_count(); ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (a.occupancy.overlap_px[k] != counts[k]) {
          why = fmt::format("R{} count {} vs countNonZero {}", i + 1, a.occupancy.overlap_px[k], counts[k]);
        } else if (a.occupancy.is_free(i) != chain.is_free(i)) {
          why = fmt::format("R{} free differs", i + 1);
        }
      }
      if (!why.empty()) {
        sf.matches_our_kernels = false;
        if (run.kernel_mismatches++ == 0) run.first_mismatch = fmt::format("frame {}: {}", f.seq, why);
      }
      check_s += std::chrono::duration<double>(Clock::now() - c0).count();
    }
    run.frames.push_back(sf);
    if (options.after_frame) options.after_frame(sf.seq);
  }
  // The check runs on this thread and is CPU-bound: taking its time off both
  // keeps the stock path's throughput and CPU figures its own.
  run.wall_s = std::chrono::duration<double>(Clock::now() - start).count() - check_s;
  run.cpu_s = core::process_cpu_s() - cpu0 - check_s;
  return run;
}

}  // namespace tgboa::bench
