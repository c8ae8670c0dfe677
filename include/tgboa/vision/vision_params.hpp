#pragma once
// Settings of the vision stages (binarize, label, correlate). Defaults follow
// the paper: bright objects, no minimum area, no safety margin, A = 0 is free.

#include <array>

#include "tgboa/core/config_error.hpp"
#include "tgboa/core/params.hpp"
#include "tgboa/vision/prefilter.hpp"

namespace tgboa::vision {

// Which Otsu class is "object". The paper's objects are white in the binary
// image. kMinority decides per frame (per band with a horizon): the class
// with fewer pixels, since the background fills most of a view.
enum class Polarity { kBright, kDark, kMinority };

inline constexpr std::array<core::Choice<Polarity>, 3> kPolarityChoices{{
    {"bright", Polarity::kBright},
    {"dark", Polarity::kDark},
    {"minority", Polarity::kMinority},
}};

// Whether the frame is thresholded as one image (the paper) or as two bands
// split at the horizon row of a level camera (the camera's cy): sky above,
// ground below, each with its own Otsu split and polarity. Their grey levels
// are two different populations, and one global split mostly separates them
// from each other rather than obstacles from either. kAttitude is kLevel for
// a camera fixed to the body: the bands meet where the horizon is at the
// frame's capture, from the camera's roll and pitch (a tilted line), and at
// row cy when a frame comes without an attitude.
enum class Horizon { kNone, kLevel, kAttitude };

inline constexpr std::array<core::Choice<Horizon>, 3> kHorizonChoices{{
    {"none", Horizon::kNone},
    {"level", Horizon::kLevel},
    {"attitude", Horizon::kAttitude},
}};

// How the ground band is thresholded. kOtsu: one split of the whole band.
// kRowMedian: each row against its own background, the row's median, with
// its own spread (the median absolute deviation): the ground's brightness
// and texture change with distance, that is with the row, and a row's
// median is the ground as long as obstacles cover less than half of it.
enum class GroundThreshold { kOtsu, kRowMedian };

inline constexpr std::array<core::Choice<GroundThreshold>, 2> kGroundThresholdChoices{{
    {"otsu", GroundThreshold::kOtsu},
    {"row_median", GroundThreshold::kRowMedian},
}};

// The grid is limited so that per-frame region data fits fixed-size arrays
// (no allocation when a frame's result is passed between stages).
inline constexpr int kMaxGridSide = 16;
inline constexpr int kMaxRegions = kMaxGridSide * kMaxGridSide;

struct VisionParams {
  Prefilter prefilter = Prefilter::kNone;
  Polarity polarity = Polarity::kBright;
  int min_object_area_px = 0;
  int safety_margin_px = 0;
  int grid_rows = 4;
  int grid_cols = 4;
  int overlap_tolerance_px = 0;
  int min_contrast_levels = 0;
  int uniform_object_level = 256;
  Horizon horizon = Horizon::kNone;
  Polarity sky_polarity = Polarity::kDark;
  Polarity ground_polarity = Polarity::kMinority;
  int sky_min_contrast_levels = -1;
  int sky_contrast_levels = 0;
  int sky_contrast_frames = 1;
  double sky_bright_share = 0.0;
  GroundThreshold ground_threshold = GroundThreshold::kOtsu;
  double row_median_k = 2.0;
  int row_median_floor_levels = 20;
  int horizon_continuation_levels = 0;
  int horizon_continuation_min_width_px = 1;

  template <class V>
  void visit(V& v) {
    v.choice("prefilter", prefilter, kPrefilterChoices,
             "Noise suppression before every threshold: none (paper) or box3 (each pixel the mean of its 3x3 "
             "neighbourhood, edges replicated: independent pixel noise divided by three, edges moved by at most "
             "one pixel)");
    v.choice("polarity", polarity, kPolarityChoices, "Which Otsu class is an object: bright (paper) or dark pixels");
    v.integer("min_object_area_px", min_object_area_px, {0, 1 << 26}, "px",
              "Connected components with fewer pixels are ignored (noise); 0 keeps all, as the paper");
    v.integer("safety_margin_px", safety_margin_px, {0, 256}, "px",
              "Objects are dilated by this many pixels (square) before the overlap is counted");
    v.integer("grid_rows", grid_rows, {3, kMaxGridSide}, "cells",
              "Rows of the region grid; 4 gives the paper's 13 regions");
    v.integer("grid_cols", grid_cols, {3, kMaxGridSide}, "cells",
              "Columns of the region grid; 4 gives the paper's 13 regions");
    v.integer("overlap_tolerance_px", overlap_tolerance_px, {0, 1 << 26}, "px",
              "A region is free when its overlap A is at most this; 0 is the paper's A = 0");
    v.integer("min_contrast_levels", min_contrast_levels, {0, 255}, "grey levels",
              "Otsu always splits a frame in two; if the class means differ by less than this the frame has no "
              "objects (an empty scene is not half obstacles). 0 keeps the paper's behaviour");
    v.integer("uniform_object_level", uniform_object_level, {0, 256}, "grey level",
              "A frame below the contrast floor whose mean is at least this (dark polarity: at most 255 minus "
              "this) is one obstacle filling the view: all blocked, not empty. 256 disables");
    v.choice("horizon", horizon, kHorizonChoices,
             "none: one Otsu split of the whole frame (paper); level: the rows above the camera's cy (sky) and "
             "those from it down (ground) are split apart, each with its own polarity and contrast floor; "
             "attitude: the same split along the horizon a body-fixed camera sees at its roll and pitch when the "
             "frame was captured (the source's, else the vehicle's at the capture; level without one)");
    v.choice("sky_polarity", sky_polarity, kPolarityChoices,
             "With horizon: level, which Otsu class of the sky band is an object (dark: the sky is the brightest "
             "thing in a daylight view)");
    v.choice("ground_polarity", ground_polarity, kPolarityChoices,
             "With horizon: level, which Otsu class of the ground band is an object (minority: obstacles there are "
             "darker or brighter than the ground)");
    v.integer("sky_min_contrast_levels", sky_min_contrast_levels, {-1, 255}, "grey levels",
              "With horizon: level, the sky band's own contrast floor (a sky's gradient and clouds are split by "
              "Otsu into classes tens of levels apart, further than a filtered frame's noise); -1: "
              "min_contrast_levels, as every other band");
    v.integer("sky_contrast_levels", sky_contrast_levels, {0, 255}, "grey levels",
              "With horizon: level, the split is made only when the sky band's median is at least this much "
              "brighter than the ground band's (there is a daylight sky to see); otherwise the frame is one image, "
              "as with horizon: none. 0 always splits");
    v.integer("sky_contrast_frames", sky_contrast_frames, {1, 100000}, "frames",
              "The sky test looks at its contrast (the sky-minus-ground median difference; see sky_bright_share) "
              "averaged over about this many frames "
              "(an exponential average, per binarizer: a flight's frames, or analyze's images in order): a near "
              "obstacle that darkens the sky for a moment does not turn a daylight scene into a flat one. 1: "
              "each frame alone");
    v.real("sky_bright_share", sky_bright_share, {0.0, 0.5}, "share of a band",
           "The sky test's contrast is also measured at the bands' bright ends: the lowest level with at most "
           "this share of the sky band above it, minus the same for a third of this share of the ground band; "
           "the larger of that and the median difference is averaged. Near obstacles covering over half the sky "
           "band hide its median, not its brightest share, while an obstacle standing on a flat scene's ground "
           "lifts the ground's bright end too. 0: the medians alone");
    v.choice("ground_threshold", ground_threshold, kGroundThresholdChoices,
             "With horizon: level, how the ground band is thresholded: otsu (one split of the band) or row_median "
             "(each row against its median: objects differ from it by more than row_median_k robust sigmas, "
             "brighter, darker or either as ground_polarity is bright, dark or minority)");
    v.real("row_median_k", row_median_k, {0.5, 50.0}, "sigmas",
           "ground_threshold: row_median: how many robust sigmas (1.4826 x the row's median absolute deviation) "
           "a pixel must differ from its row's median to be an object");
    v.integer("row_median_floor_levels", row_median_floor_levels, {0, 255}, "grey levels",
              "ground_threshold: row_median: the smallest difference from the row's median that is an object, "
              "whatever the spread (a smooth row is not all texture)");
    v.integer("horizon_continuation_levels", horizon_continuation_levels, {0, 255}, "grey levels",
              "With horizon: level, an object that reaches the horizon from one band continues into the other, "
              "column by column, while the pixels stay within this many levels of the column's mean over the 4 "
              "rows on the object's side (an obstacle across the horizon is one surface, whose ground or sky part "
              "can match the background there). 0: off");
    v.integer("horizon_continuation_min_width_px", horizon_continuation_min_width_px, {1, 1 << 16}, "px",
              "horizon_continuation_levels: only columns in runs at least this wide, object on all 4 rows next to "
              "the horizon, continue (the image's edges and ground texture leave narrower slivers there, which "
              "would grow into strips)");
  }
  void validate() const {
    if (horizon_continuation_levels > 0 && horizon == Horizon::kNone) {
      throw core::ConfigError("vision.horizon_continuation_levels",
                              "objects continue across a horizon: it needs vision.horizon: level");
    }
    if (ground_threshold == GroundThreshold::kRowMedian && horizon == Horizon::kNone) {
      throw core::ConfigError("vision.ground_threshold", "row_median thresholds the ground band: it needs vision.horizon: level");
    }
  }
};

}  // namespace tgboa::vision
