#pragma once
// An obstacle that crosses the horizon shows the same surface on both sides
// of it, while the background behind it changes from sky to ground: its
// ground part can match the ground (a grey box below a grey horizon), its
// sky part the sky (a bright pole against a bright sky), and a band's own
// rule then sees only one of the two. With
// VisionParams::horizon_continuation_levels an object that reaches the
// horizon from one band continues into the other, column by column, while
// the pixels stay within that many levels of the column's mean over the
// kReferenceRows rows on the object's side of the horizon. A column
// continues only when all those rows are object there, in a run of such
// columns at least horizon_continuation_min_width_px wide: the image's edges
// and ground texture leave slivers at the horizon that, continued, would
// grow into strips. Only for a frame split at a row (vision.horizon: level,
// or attitude without roll).
//
// Thread safety: the function is pure over the caller's buffers; a
// HorizonContinuation belongs to one thread (the one of the Binarizer or
// ComponentLabeller that holds it).

#include <cstdint>

#include "tgboa/core/gray_view.hpp"
#include "tgboa/vision/otsu.hpp"  // BinarizeDecision, HorizonContinuation

namespace tgboa::vision {

// Whether pixel p of frame row y is an object by the rule of `band` (row y's
// bounds for a kRows band: a frame split at a row).
[[nodiscard]] inline bool band_object(const BinarizeDecision::Band& band, const RowBounds* rows, int y,
                                      std::uint8_t p) noexcept {
  switch (band.fill) {
    case BinarizeDecision::Fill::kThreshold:
      return band.dark ? p <= band.threshold : p > band.threshold;
    case BinarizeDecision::Fill::kRows: {
      const auto line = static_cast<std::size_t>(y);
      return p < rows->lo[line] || p > rows->hi[line];
    }
    case BinarizeDecision::Fill::kFull:
      return true;
    case BinarizeDecision::Fill::kEmpty:
      return false;
  }
  return false;
}

// Where the objects of gray, thresholded by decision, continue across its
// horizon (none unless decision.continuation_levels > 0 and the frame is
// split at a row strictly inside it). A column continues downwards when its
// R = min(kReferenceRows, split) sky rows next to the horizon are all
// objects by the sky band's rule, and upwards when its R ground rows next to
// it are by the ground band's, in runs of at least
// decision.continuation_min_width_px such columns; it stops at the first
// pixel p with |R p - S| > R levels, S the column's sum over those R rows.
void continue_across_horizon(const core::GrayView& gray, const BinarizeDecision& decision, HorizonContinuation& out);

}  // namespace tgboa::vision
