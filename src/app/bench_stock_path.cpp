#include "bench_stock_path.hpp"

#include <fmt/format.h>

#include <chrono>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "tgboa/ingest/bgr_file_decoder.hpp"
#include "tgboa/plan/frame_analyzer.hpp"
#include "tgboa/vision/gray_view_of.hpp"
#include "tgboa/vision/region_grid.hpp"

namespace tgboa::app::bench {

namespace {

std::int64_t since_ns(std::chrono::steady_clock::time_point t0, std::chrono::steady_clock::time_point t1) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
}

}  // namespace

StockRun run_stock_path(const std::string& file, const Profile& profile, const StockOptions& options) {
  using Clock = std::chrono::steady_clock;
  const vision::VisionParams& vp = profile.vision;
  ingest::BgrFileDecoder decoder = ingest::BgrFileDecoder::open(file);
  plan::FrameAnalyzer analyzer(vp, profile.camera, profile.plan);

  StockRun run;
  run.frames.reserve(options.expected_frames);
  double check_s = 0.0;
  cv::Mat gray, mask, labels, stats, centroids, keep_lut;
  std::vector<int> counts;
  std::unique_ptr<vision::RegionGrid> grid;
  const int threshold_type = vp.polarity == vision::Polarity::kBright ? cv::THRESH_BINARY : cv::THRESH_BINARY_INV;

  const double cpu0 = process_cpu_s();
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
    const int threshold = static_cast<int>(cv::threshold(gray, mask, 0, 255, threshold_type | cv::THRESH_OTSU));
    const Clock::time_point t3 = Clock::now();
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    const Clock::time_point t4 = Clock::now();
    if (!grid || grid->width_px() != f.width_px || grid->height_px() != f.height_px) {
      grid = std::make_unique<vision::RegionGrid>(f.width_px, f.height_px, vp.grid_rows, vp.grid_cols);
      counts.assign(static_cast<std::size_t>(grid->region_count()), 0);
    }
    if (vp.min_object_area_px > 0) {
      // Objects below the minimum area are erased before counting, as the paper's filter does.
      keep_lut.create(1, n, CV_8U);
      for (int i = 0; i < n; ++i) {
        keep_lut.at<std::uint8_t>(i) = i > 0 && stats.at<int>(i, cv::CC_STAT_AREA) >= vp.min_object_area_px ? 255 : 0;
      }
      for (int y = 0; y < mask.rows; ++y) {
        const int* l = labels.ptr<int>(y);
        std::uint8_t* m = mask.ptr<std::uint8_t>(y);
        for (int x = 0; x < mask.cols; ++x) m[x] = keep_lut.at<std::uint8_t>(l[x]);
      }
    }
    StockFrame sf;
    for (int i = 0; i < grid->region_count(); ++i) {
      const vision::PixelRect& r = grid->region(i).rect;
      const int c = cv::countNonZero(mask(cv::Rect(r.x_px, r.y_px, r.width_px, r.height_px)));
      counts[static_cast<std::size_t>(i)] = c;
      if (c <= vp.overlap_tolerance_px) sf.free[static_cast<std::size_t>(i / 64)] |= std::uint64_t{1} << (i % 64);
    }
    const Clock::time_point t5 = Clock::now();

    sf.seq = f.seq;
    sf.decode_ns = since_ns(t0, t1);
    sf.cvt_ns = since_ns(t1, t2);
    sf.threshold_ns = since_ns(t2, t3);
    sf.cc_ns = since_ns(t3, t4);
    sf.count_ns = since_ns(t4, t5);
    sf.threshold = threshold;

    if (options.check_against_our_kernels) {
      const Clock::time_point c0 = Clock::now();
      // Untimed: our kernels on the same gray image must give the same answer.
      const plan::FrameAnalysis& a = analyzer.analyze(vision::gray_view_of(gray));
      sf.ours_vision_us = a.timing_us.binarize + a.timing_us.label + a.timing_us.correlate;
      sf.ours_chain_us = sf.ours_vision_us + a.timing_us.plan;
      std::string why;
      if (a.threshold != threshold) why = fmt::format("threshold {} vs OpenCV {}", a.threshold, threshold);
      for (int i = 0; why.empty() && i < grid->region_count(); ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (a.occupancy.overlap_px[k] != counts[k]) {
          why = fmt::format("R{} count {} vs countNonZero {}", i + 1, a.occupancy.overlap_px[k], counts[k]);
        } else if (a.occupancy.is_free(i) != (counts[k] <= vp.overlap_tolerance_px)) {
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
  run.cpu_s = process_cpu_s() - cpu0 - check_s;
  return run;
}

}  // namespace tgboa::app::bench
