#pragma once
// Noise suppression before the threshold. Otsu and the row test classify
// each pixel alone: with sensor noise comparable to the gap between an
// obstacle's grey level and its background's, a share of the background
// crosses the threshold pixel by pixel and an empty view's noise is split as
// if it held objects. A 3x3 mean divides independent pixel noise by three
// and moves an edge by at most one pixel. The paper has no filter (kNone).
//
// Thread safety: pure functions over the caller's buffers; any thread.

#include <array>

#include "tgboa/core/gray_view.hpp"
#include "tgboa/core/image_buffer.hpp"
#include "tgboa/core/params.hpp"

namespace tgboa::vision {

enum class Prefilter { kNone, kBox3 };

inline constexpr std::array<core::Choice<Prefilter>, 2> kPrefilterChoices{{
    {"none", Prefilter::kNone},
    {"box3", Prefilter::kBox3},
}};

// dst = the 3x3 box mean of src, each pixel rounded to nearest, edges
// replicated: exactly cv::blur(src, dst, {3, 3}, {-1, -1}, BORDER_REPLICATE).
// dst is reshaped to src's size; it allocates only when dst was not reserved
// for a frame this large. src must not be dst's pixels.
void box3_filter(const core::GrayView& src, core::ImageBuffer& dst);

// The image the vision stages threshold: gray itself with kNone, otherwise
// gray filtered into scratch (and a view of scratch).
[[nodiscard]] core::GrayView prefiltered(Prefilter filter, const core::GrayView& gray, core::ImageBuffer& scratch);

}  // namespace tgboa::vision
