#pragma once
// Otsu's threshold and the binary object mask (paper section 2.2).
//
// otsu_threshold() returns exactly what cv::threshold(src, dst, 0, 255,
// THRESH_BINARY | THRESH_OTSU) returns on the same image: the same histogram,
// the same double-precision between-class variance sweep and the same
// strict-greater tie rule, so the two never disagree by one grey level.

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "tgboa/core/gray_view.hpp"
#include "tgboa/core/image_buffer.hpp"
#include "tgboa/vision/vision_params.hpp"

namespace tgboa::vision {

using Histogram = std::array<std::uint32_t, 256>;

// 256-bin histogram of an 8-bit image (any stride). Pure function, any thread.
void compute_histogram(const core::GrayView& gray, Histogram& out) noexcept;

// Otsu's threshold from a histogram of pixel_count pixels; 0 for an empty image.
[[nodiscard]] int otsu_threshold(const Histogram& histogram) noexcept;

// Mean grey level of the pixels <= threshold and of those above it (the two
// Otsu classes); a class with no pixels has the mean of the other.
struct ClassMeans {
  double below = 0.0;
  double above = 0.0;
};
[[nodiscard]] ClassMeans class_means(const Histogram& histogram, int threshold) noexcept;
[[nodiscard]] int otsu_threshold(const core::GrayView& gray) noexcept;

// What the binarize stage decided for a frame, without the mask: threshold
// it at `threshold` (bright objects p > T, dark p <= T), or, below the
// contrast floor, no objects (kEmpty) or one filling the view (kFull).
// `threshold` is Otsu's in every case, as process() returns it. `dark` is
// the polarity the decision resolved (kMinority picks per frame).
//
// With a horizon (VisionParams::horizon = level) the fields above decide the
// rows above split_row_px (the sky band) and `ground` the rows from it down;
// without one split_row_px is kNoSplit and `ground` is unused. A ground band
// thresholded row by row (GroundThreshold::kRowMedian) has fill kRows: row y
// is object outside [rows->lo[y], rows->hi[y]], and `rows` points at the
// bounds decide() wrote, which the decision's user must keep alive with it.

// Per-row background intervals, indexed by the frame's row (only the rows of
// a kRows band are written). Reserve for the tallest frame to keep decide()
// from allocating.
struct RowBounds {
  std::vector<std::uint8_t> lo;
  std::vector<std::uint8_t> hi;
  void reserve(int max_height_px) {
    lo.reserve(static_cast<std::size_t>(max_height_px));
    hi.reserve(static_cast<std::size_t>(max_height_px));
  }
};

struct BinarizeDecision {
  enum class Fill { kThreshold, kEmpty, kFull, kRows };
  static constexpr int kNoSplit = 1 << 30;
  struct Band {
    int threshold = 0;
    Fill fill = Fill::kThreshold;
    bool dark = false;
  };
  int threshold = 0;
  Fill fill = Fill::kThreshold;
  bool dark = false;
  int split_row_px = kNoSplit;
  Band ground;
  const RowBounds* rows = nullptr;

  [[nodiscard]] Band sky() const noexcept { return Band{threshold, fill, dark}; }
};

// The binarize stage's algorithm. Not thread-safe: one instance per stage
// thread (the binarize stage's); decide(), process(), last_low_contrast()
// and histogram() from that thread only.
class Binarizer {
 public:
  explicit Binarizer(Polarity polarity = Polarity::kBright, int min_contrast_levels = 0,
                     int uniform_object_level = 256) noexcept
      : polarity_(polarity), min_contrast_levels_(min_contrast_levels), uniform_object_level_(uniform_object_level) {}
  // horizon_cy_px: the camera's principal row (plan::CameraParams::cy_px),
  // where a level camera sees the horizon; NaN is the image centre H/2, as
  // the camera model's "auto". Used only with params.horizon = level.
  explicit Binarizer(const VisionParams& params, double horizon_cy_px = std::numeric_limits<double>::quiet_NaN()) noexcept
      : Binarizer(params.polarity, params.min_contrast_levels, params.uniform_object_level) {
    horizon_ = params.horizon;
    sky_polarity_ = params.sky_polarity;
    sky_min_contrast_levels_ =
        params.sky_min_contrast_levels < 0 ? params.min_contrast_levels : params.sky_min_contrast_levels;
    ground_polarity_ = params.ground_polarity;
    horizon_cy_px_ = horizon_cy_px;
    sky_contrast_levels_ = params.sky_contrast_levels;
    sky_contrast_frames_ = params.sky_contrast_frames;
    ground_threshold_ = params.ground_threshold;
    row_median_k_ = params.row_median_k;
    row_median_floor_levels_ = params.row_median_floor_levels;
  }

  // Thresholds gray into mask (255 = object, 0 = background) and returns the
  // Otsu threshold (of the sky band with a horizon). Bright objects are
  // pixels > T (cv::THRESH_BINARY), dark objects pixels <= T
  // (THRESH_BINARY_INV). mask must already fit the frame
  // (ImageBuffer::reserve), so this does not allocate. With a contrast
  // floor, a frame (band) whose class means differ by less than it gets an
  // empty mask (no objects) and the threshold is still returned -- unless
  // its mean is on the object side of uniform_object_level (bright: >= it,
  // dark: <= 255 - it; minority: never): then one obstacle fills the view
  // (band) and the mask is full. process() is decide() followed by writing
  // the decision's mask (SIMD).
  int process(const core::GrayView& gray, core::ImageBuffer& mask) noexcept;

  // The histogram, Otsu and the contrast rule of process(), without the mask:
  // for ComponentLabeller::process(gray, decision), which labels the frame
  // directly. Updates last_low_contrast() and histogram(). Does not allocate.
  [[nodiscard]] BinarizeDecision decide(const core::GrayView& gray) noexcept;
  // The same, writing a kRows band's bounds into `rows` (the pipeline keeps
  // them in the frame's slot, beside the decision that points at them);
  // decide(gray) writes into the binarizer's own. Allocates only when rows
  // holds fewer rows than the frame.
  [[nodiscard]] BinarizeDecision decide(const core::GrayView& gray, RowBounds& rows) noexcept;

  // The configured polarity of a frame without a horizon (kMinority: the
  // decision says which class it picked).
  [[nodiscard]] Polarity polarity() const noexcept { return polarity_; }

  // The row where the ground band begins in a frame this tall: the horizon
  // of a level camera, clamped to [0, height]; kNoSplit without a horizon.
  // (A frame without a sky brighter than its ground by sky_contrast_levels,
  // averaged over sky_contrast_frames, is still decided unsplit: the
  // decision's split_row_px says.)
  [[nodiscard]] int split_row_px(int height_px) const noexcept;

  // Whether the last frame (any band of it) fell below the contrast floor.
  [[nodiscard]] bool last_low_contrast() const noexcept { return low_contrast_; }

  // The histogram of the last frame (both bands).
  [[nodiscard]] const Histogram& histogram() const noexcept { return histogram_; }

 private:
  // Otsu, polarity and the contrast rule (floor min_contrast_levels, 0:
  // none) for the pixels counted in h.
  BinarizeDecision::Band decide_band(const Histogram& h, Polarity polarity, int min_contrast_levels) noexcept;
  // Each row of band (rows y_begin.. of the frame) against its median; the
  // rows' histograms add up to the band's, which is written to band_histogram
  // (so the band is read once, not once for the rows and once for Otsu).
  void row_median_bounds(const core::GrayView& band, int y_begin, RowBounds& rows,
                         Histogram& band_histogram) const noexcept;

  Polarity polarity_;
  int min_contrast_levels_;
  int uniform_object_level_;
  Horizon horizon_ = Horizon::kNone;
  Polarity sky_polarity_ = Polarity::kDark;
  int sky_min_contrast_levels_ = 0;
  Polarity ground_polarity_ = Polarity::kMinority;
  double horizon_cy_px_ = std::numeric_limits<double>::quiet_NaN();
  int sky_contrast_levels_ = 0;
  int sky_contrast_frames_ = 1;
  // The running average of sky median - ground median (NaN before the first frame).
  double sky_contrast_average_ = std::numeric_limits<double>::quiet_NaN();
  // Whether the last frame with both bands was split (its sky test passed):
  // the next frame's row medians are computed before its own test only then, since
  // the test changes slowly; a frame that decides otherwise costs one more
  // pass over its ground band, never a different result.
  bool expect_split_ = true;
  GroundThreshold ground_threshold_ = GroundThreshold::kOtsu;
  double row_median_k_ = 2.0;
  int row_median_floor_levels_ = 20;
  RowBounds own_rows_;
  bool low_contrast_ = false;
  Histogram histogram_{};
  Histogram ground_histogram_{};
};

}  // namespace tgboa::vision
