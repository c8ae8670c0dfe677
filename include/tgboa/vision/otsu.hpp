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
// without one split_row_px is kNoSplit and `ground` is unused. With horizon =
// attitude and a rolled camera, split_row_px is kTilted and the bands are
// the pixels on either side of `horizon` (HorizonLine::sky). A ground band
// thresholded row by row (GroundThreshold::kRowMedian) has fill kRows: a
// ground pixel (x, y) is object outside [rows->lo[l], rows->hi[l]], l =
// rows->line(x, y) (its row, or below a tilted horizon its line along it),
// and `rows` points at the bounds decide() wrote, which the decision's user
// must keep alive with it.

// The background intervals of a kRows band, one per ground line. The lines
// are the frame's rows below a level horizon (only the band's rows are
// written). Below a tilted one they run parallel to the horizon, since the
// ground's distance, and with it its brightness and texture, is constant
// along the horizon and not along a row: pixel (x, y) is then on line
// y + line_of_column[x]. Reserve for the largest frame to keep decide()
// from allocating.
struct RowBounds {
  std::vector<std::uint8_t> lo;
  std::vector<std::uint8_t> hi;
  std::vector<std::int32_t> line_of_column;  // empty: the lines are the rows

  [[nodiscard]] int line(int x, int y) const noexcept {
    return line_of_column.empty() ? y : y + line_of_column[static_cast<std::size_t>(x)];
  }
  void reserve(int max_width_px, int max_height_px) {
    // Lines at most 45 degrees from the rows: at most H + W of them.
    const auto lines = static_cast<std::size_t>(max_height_px) + static_cast<std::size_t>(max_width_px) + 1;
    lo.reserve(lines);
    hi.reserve(lines);
    line_of_column.reserve(static_cast<std::size_t>(max_width_px));
  }
};

// The camera's attitude when the frame was captured, relative to a level
// camera looking the same way: roll and pitch as the vehicle's (FLU, pitch
// positive nose down), for a camera fixed to the body along its x axis.
struct CameraAttitude {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
};

// The pinhole intrinsics the horizon is placed with (plan::CameraParams:
// NaN cx, cy are the image centre). NaN focal lengths leave the horizon
// where a level camera sees it (row cy), whatever the attitude.
struct HorizonCamera {
  double fx_px = std::numeric_limits<double>::quiet_NaN();
  double fy_px = std::numeric_limits<double>::quiet_NaN();
  double cx_px = std::numeric_limits<double>::quiet_NaN();
  double cy_px = std::numeric_limits<double>::quiet_NaN();
};

// The horizon as a frame shows it: pixel (x, y) shows the sky when the ray
// through its centre points above the horizontal,
//   up(x, y) = up0 + up_per_x (x + 0.5) + up_per_y (y + 0.5) > 0
// (up is the ray's world z per unit of the optical axis). A row's sky is
// then a prefix or a suffix of it (or all or none), which sky_span() gives.
struct HorizonLine {
  double up0 = 0.0;
  double up_per_x = 0.0;
  double up_per_y = 0.0;

  // Columns [begin, end) of row y, in a frame width_px wide, that show the sky.
  struct Span {
    int begin = 0;
    int end = 0;
  };
  [[nodiscard]] bool sky(int x, int y) const noexcept {
    return up0 + up_per_x * (x + 0.5) + up_per_y * (y + 0.5) > 0.0;
  }
  [[nodiscard]] Span sky_span(int y, int width_px) const noexcept;
};

struct BinarizeDecision {
  enum class Fill { kThreshold, kEmpty, kFull, kRows };
  static constexpr int kNoSplit = 1 << 30;
  // split_row_px of a frame whose horizon is tilted: the bands meet along
  // `horizon`, not at a row.
  static constexpr int kTilted = -1;
  struct Band {
    int threshold = 0;
    Fill fill = Fill::kThreshold;
    bool dark = false;
  };
  int threshold = 0;
  Fill fill = Fill::kThreshold;
  bool dark = false;
  int split_row_px = kNoSplit;
  HorizonLine horizon;  // where the bands meet when split_row_px is kTilted
  Band ground;
  const RowBounds* rows = nullptr;
  // > 0: objects at the horizon continue across it while within this many
  // levels (horizon_continuation.hpp); only in a frame split at a row.
  int continuation_levels = 0;
  int continuation_min_width_px = 1;  // narrower runs at the horizon are not continued

  [[nodiscard]] bool tilted() const noexcept { return split_row_px == kTilted; }

  [[nodiscard]] Band sky() const noexcept { return Band{threshold, fill, dark}; }
};

// Where objects continue across the horizon (continue_across_horizon(),
// horizon_continuation.hpp).
struct HorizonContinuation {
  // The rows next to the horizon whose mean a column's continuation stays near.
  static constexpr int kReferenceRows = 4;
  // Rows are kept in 16 bits (for the vector compares): a taller frame is not continued.
  static constexpr int kMaxHeightPx = 32767;

  // Per column x, the object continues over rows [top[x], split) of the sky
  // band and [split, bottom[x]) of the ground band (top = bottom = split:
  // not at all). Valid for the last continue_across_horizon() call.
  std::vector<std::int16_t> top;
  std::vector<std::int16_t> bottom;
  int split_row_px = 0;
  // The rows any column continues into: [first_row_px, end_row_px).
  int first_row_px = 0;
  int end_row_px = 0;

  [[nodiscard]] bool any() const noexcept { return first_row_px < end_row_px; }
  // Whether pixel (x, y) is continued (y in [first_row_px, end_row_px)).
  [[nodiscard]] bool covers(int x, int y) const noexcept {
    const auto c = static_cast<std::size_t>(x);
    return y < split_row_px ? top[c] <= y : y < bottom[c];
  }

  // Room for frames up to this wide; continue_across_horizon() then does not allocate.
  void reserve(int max_width_px);

  // Scratch of the walk: each column's sum over the reference rows.
  std::vector<std::int16_t> sums;
};

// The binarize stage's algorithm. Not thread-safe: one instance per stage
// thread (the binarize stage's); decide(), process(), last_low_contrast()
// and histogram() from that thread only.
class Binarizer {
 public:
  explicit Binarizer(Polarity polarity = Polarity::kBright, int min_contrast_levels = 0,
                     int uniform_object_level = 256) noexcept
      : polarity_(polarity), min_contrast_levels_(min_contrast_levels), uniform_object_level_(uniform_object_level) {}
  // camera: where a level camera sees the horizon (row cy; NaN is the image
  // centre H/2, as the camera model's "auto") and, for horizon = attitude,
  // the focal lengths that place it for a tilted one. Unused without a horizon.
  explicit Binarizer(const VisionParams& params, const HorizonCamera& camera = {}) noexcept
      : Binarizer(params.polarity, params.min_contrast_levels, params.uniform_object_level) {
    horizon_ = params.horizon;
    camera_ = camera;
    sky_polarity_ = params.sky_polarity;
    sky_min_contrast_levels_ =
        params.sky_min_contrast_levels < 0 ? params.min_contrast_levels : params.sky_min_contrast_levels;
    ground_polarity_ = params.ground_polarity;
    sky_contrast_levels_ = params.sky_contrast_levels;
    sky_contrast_frames_ = params.sky_contrast_frames;
    sky_bright_share_ = params.sky_bright_share;
    ground_threshold_ = params.ground_threshold;
    row_median_k_ = params.row_median_k;
    row_median_floor_levels_ = params.row_median_floor_levels;
    continuation_levels_ = params.horizon_continuation_levels;
    continuation_min_width_px_ = params.horizon_continuation_min_width_px;
  }
  // A level camera whose principal row is horizon_cy_px.
  Binarizer(const VisionParams& params, double horizon_cy_px) noexcept
      : Binarizer(params, HorizonCamera{.cy_px = horizon_cy_px}) {}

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
  // The same for a camera with this attitude (decide(gray, rows, attitude)).
  int process(const core::GrayView& gray, core::ImageBuffer& mask, const CameraAttitude* attitude) noexcept;

  // The histogram, Otsu and the contrast rule of process(), without the mask:
  // for ComponentLabeller::process(gray, decision), which labels the frame
  // directly. Updates last_low_contrast() and histogram(). Does not allocate.
  [[nodiscard]] BinarizeDecision decide(const core::GrayView& gray) noexcept;
  // The same, writing a kRows band's bounds into `rows` (the pipeline keeps
  // them in the frame's slot, beside the decision that points at them);
  // decide(gray) writes into the binarizer's own. Allocates only when rows
  // holds fewer lines than the frame has (or, below a tilted horizon, when
  // the frame is larger than reserve() said).
  [[nodiscard]] BinarizeDecision decide(const core::GrayView& gray, RowBounds& rows) noexcept;
  // With horizon = attitude, the bands meet where a camera with this
  // attitude sees the horizon; null (not known) is a level camera. Other
  // horizon settings ignore it.
  [[nodiscard]] BinarizeDecision decide(const core::GrayView& gray, RowBounds& rows,
                                        const CameraAttitude* attitude) noexcept;

  // Where a camera with this attitude sees the horizon in a frame of this
  // size (the camera's focal lengths and centre; level without them).
  [[nodiscard]] HorizonLine horizon_line(int width_px, int height_px, const CameraAttitude& attitude) const noexcept;

  // The configured polarity of a frame without a horizon (kMinority: the
  // decision says which class it picked).
  [[nodiscard]] Polarity polarity() const noexcept { return polarity_; }

  // The row where the ground band begins in a frame this tall: the horizon
  // of a level camera, clamped to [0, height]; kNoSplit without a horizon.
  // (A frame without a sky brighter than its ground by sky_contrast_levels,
  // averaged over sky_contrast_frames, is still decided unsplit: the
  // decision's split_row_px says.)
  [[nodiscard]] int split_row_px(int height_px) const noexcept;

  // Whether the last frame (any band of it that Otsu split) fell below the
  // contrast floor.
  [[nodiscard]] bool last_low_contrast() const noexcept { return low_contrast_; }

  // The histogram of the pixels the last frame's Otsu splits counted: the
  // whole frame, or both bands; a ground band thresholded line by line
  // (Fill::kRows) has no Otsu split and is not in it.
  [[nodiscard]] const Histogram& histogram() const noexcept { return histogram_; }

  // Reserves what a tilted horizon's ground lines need in a frame this
  // large (decide() allocates it otherwise, the first time).
  void reserve(int max_width_px, int max_height_px);

 private:
  // Otsu, polarity and the contrast rule (floor min_contrast_levels, 0:
  // none) for the pixels counted in h.
  BinarizeDecision::Band decide_band(const Histogram& h, Polarity polarity, int min_contrast_levels) noexcept;
  // Each row of band (rows y_begin.. of the frame) against its median.
  // ground(y) gives the columns of frame row y that are ground ([0, W) below
  // a level horizon).
  template <class GroundColumns>
  void row_median_bounds(const core::GrayView& band, int y_begin, RowBounds& rows,
                         GroundColumns&& ground) const noexcept;
  // decide() with the bands meeting at row split (kNoSplit: one band).
  BinarizeDecision decide_split(const core::GrayView& gray, RowBounds& rows, int split) noexcept;
  // The ground below a tilted horizon against each ground line's median
  // (RowBounds): the same rule as row_median_bounds(), along the lines, from
  // each line's counts, which add up to the band's histogram (band_histogram).
  void line_median_bounds(const core::GrayView& gray, const HorizonLine& line, RowBounds& rows,
                          Histogram& band_histogram);
  // A line's bounds from its median and median absolute deviation.
  void set_bounds(int median, int mad, std::size_t line, RowBounds& rows) const noexcept;
  // decide() for a horizon that crosses rows: the same bands, rules and sky
  // test, with each row split at its sky span.
  BinarizeDecision decide_tilted(const core::GrayView& gray, RowBounds& rows, const HorizonLine& line) noexcept;
  // A band's levels the sky test compares.
  struct BandLevels {
    int median = 0;
    int bright = 0;  // at the band's bright share; 0 without sky_bright_share
  };
  // The levels of a band of n pixels at bright share `share`, from
  // rank(need), the lowest level with at least `need` of them at or below it.
  template <class Rank>
  [[nodiscard]] BandLevels band_levels(std::uint64_t n, double share, Rank&& rank) const noexcept;
  // The ground's levels from its histogram.
  [[nodiscard]] BandLevels ground_levels(const Histogram& ground) const noexcept;
  // The sky test (sky_contrast_levels, sky_bright_share) on this frame's sky
  // histogram and the ground band's levels.
  bool sky_seen(bool both_bands, BandLevels ground) noexcept;
  // Both paths' decision from the sky's histogram (histogram_), the ground's
  // levels and, unless row_median, its histogram (ground_histogram_;
  // both_bands: neither is empty): the sky test, then one image (split_row_px
  // kNoSplit; count_ground() first fills ground_histogram_ where it is not)
  // or each band's rule (split_row_px 0, for the caller to place;
  // row_median: the ground by `rows`). Leaves histogram() in histogram_.
  template <class CountGround>
  BinarizeDecision decide_bands(bool both_bands, bool row_median, BandLevels ground, RowBounds& rows,
                                CountGround&& count_ground) noexcept;

  Polarity polarity_;
  int min_contrast_levels_;
  int uniform_object_level_;
  Horizon horizon_ = Horizon::kNone;
  Polarity sky_polarity_ = Polarity::kDark;
  int sky_min_contrast_levels_ = 0;
  Polarity ground_polarity_ = Polarity::kMinority;
  HorizonCamera camera_;
  int sky_contrast_levels_ = 0;
  int sky_contrast_frames_ = 1;
  double sky_bright_share_ = 0.0;
  // The running average of the sky test's contrast (NaN before the first frame).
  double sky_contrast_average_ = std::numeric_limits<double>::quiet_NaN();
  // Whether the last frame with both bands was split (its sky test passed):
  // the next frame's row medians are computed before its own test only then, since
  // the test changes slowly; a frame that decides otherwise costs one more
  // pass over its ground band, never a different result.
  bool expect_split_ = true;
  GroundThreshold ground_threshold_ = GroundThreshold::kOtsu;
  double row_median_k_ = 2.0;
  int row_median_floor_levels_ = 20;
  int continuation_levels_ = 0;
  int continuation_min_width_px_ = 1;
  // process()'s continuation of the mask across the horizon.
  HorizonContinuation continuation_;
  RowBounds own_rows_;
  // Per ground line, 256 counts (line_median_bounds; zero between calls).
  std::vector<std::uint16_t> line_counts_;
  bool low_contrast_ = false;
  Histogram histogram_{};
  Histogram ground_histogram_{};
};

}  // namespace tgboa::vision
