#include "tgboa/vision/prefilter.hpp"

#include "simd_rows.hpp"

namespace tgboa::vision {

void box3_filter(const core::GrayView& src, core::ImageBuffer& dst) {
  dst.reshape(src.width_px, src.height_px);
  if (src.empty()) return;
  detail::box3_rows(src, dst.data(), static_cast<std::size_t>(src.width_px));
}

core::GrayView prefiltered(Prefilter filter, const core::GrayView& gray, core::ImageBuffer& scratch) {
  switch (filter) {
    case Prefilter::kBox3:
      box3_filter(gray, scratch);
      return scratch.view();
    case Prefilter::kNone:
      break;
  }
  return gray;
}

}  // namespace tgboa::vision
