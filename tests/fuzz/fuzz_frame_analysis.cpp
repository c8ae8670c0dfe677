// libFuzzer target: arbitrary bytes as a frame of arbitrary size through the
// whole TGBOA chain (Otsu -> components -> region correlation -> planner,
// plan::FrameAnalyzer, the algorithm objects the pipeline's stages run).
//
// Input: an 8-byte header, then pixels (repeated to fill the frame).
//   [0..1] width - 1  (11 bits: 1..2048)     [2..3] height - 1 (11 bits: 1..2048)
//   [4]    row padding (stride = width + pad) [5] flags: bit 0 dark objects,
//          bits 1-2 safety margin, bits 3-4 minimum area, bit 5 forced region,
//          bit 6 a second pass at another size on the same analyzer
//   [6]    grid: rows = 3 + low nibble, cols = 3 + high nibble (clamped to 16)
//   [7]    forced region id / minimum contrast
// Frames smaller than the grid are rejected with std::invalid_argument (the
// documented behaviour of RegionGrid); anything else that throws, crashes or
// breaks an invariant is a bug.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "tgboa/plan/frame_analyzer.hpp"

namespace {

void check(bool ok) {
  if (!ok) __builtin_trap();
}

void analyze_once(tgboa::plan::FrameAnalyzer& analyzer, const tgboa::vision::VisionParams& vp,
                  const tgboa::core::GrayView& view, int forced) {
  if (view.width_px < vp.grid_cols || view.height_px < vp.grid_rows) {
    bool threw = false;
    try {
      (void)analyzer.analyze(view, forced);
    } catch (const std::invalid_argument&) {
      threw = true;
    }
    check(threw);
    return;
  }
  const tgboa::plan::FrameAnalysis& a = analyzer.analyze(view, forced);
  check(a.threshold >= 0 && a.threshold <= 255);
  check(a.occupancy.region_count == analyzer.grid().region_count());
  check(a.occupancy.region_count > 0 && a.occupancy.region_count <= tgboa::vision::kMaxRegions);
  check(a.occupancy.free_count >= 0 && a.occupancy.free_count <= a.occupancy.region_count);
  int free = 0;
  for (int i = 0; i < a.occupancy.region_count; ++i) {
    check(a.occupancy.overlap_px[static_cast<std::size_t>(i)] >= 0);
    if (a.occupancy.is_free(i)) ++free;
  }
  check(free == a.occupancy.free_count);
  check(a.plan.selected_index >= -1 && a.plan.selected_index < a.occupancy.region_count);
  if (a.plan.selected_index >= 0) check(a.occupancy.is_free(a.plan.selected_index));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 8) return 0;
  int width = 1 + ((data[0] | data[1] << 8) & 0x7ff);
  int height = 1 + ((data[2] | data[3] << 8) & 0x7ff);
  const int pad = data[4];
  const std::uint8_t flags = data[5];
  while (static_cast<long long>(width) * height > (1 << 18)) height /= 2;  // at most 256 kpx: fast executions

  tgboa::vision::VisionParams vp;
  vp.polarity = (flags & 1) != 0 ? tgboa::vision::Polarity::kDark : tgboa::vision::Polarity::kBright;
  static constexpr int kMargins[] = {0, 1, 7, 256};
  static constexpr int kAreas[] = {0, 1, 50, 1 << 26};
  vp.safety_margin_px = kMargins[(flags >> 1) & 3];
  vp.min_object_area_px = kAreas[(flags >> 3) & 3];
  vp.grid_rows = std::min(16, 3 + (data[6] & 0x0f));
  vp.grid_cols = std::min(16, 3 + (data[6] >> 4));
  vp.min_contrast_levels = (flags & 0x20) != 0 ? 0 : data[7] % 64;
  const int forced = (flags & 0x20) != 0 ? data[7] % 260 : 0;
  try {
    vp.validate();
  } catch (const std::exception&) {
    return 0;  // a combination the profile reader would reject
  }

  const std::ptrdiff_t stride = width + pad;
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(stride) * static_cast<std::size_t>(height));
  const std::uint8_t* src = data + 8;
  const std::size_t n = size - 8;
  for (std::size_t i = 0; i < pixels.size() && n > 0; ++i) pixels[i] = src[i % n];

  tgboa::plan::FrameAnalyzer analyzer(vp, tgboa::plan::CameraParams{}, tgboa::plan::PlanParams{});
  const tgboa::core::GrayView view{pixels.data(), width, height, stride};
  analyze_once(analyzer, vp, view, forced);
  if ((flags & 0x40) != 0) {
    // A size change on the same analyzer (the pipeline's resolution change), then back.
    const tgboa::core::GrayView smaller{pixels.data() + pad / 2, std::max(1, width / 2), std::max(1, height - 1), stride};
    analyze_once(analyzer, vp, smaller, forced);
    analyze_once(analyzer, vp, view, forced);
  }
  return 0;
}
