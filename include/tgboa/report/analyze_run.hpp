#pragma once
// `tgboa analyze` as one call: every image is read (gray_image.hpp),
// analysed, and reported as text (analysis_text.hpp) or one JSON line each
// (analysis_json.hpp), with the annotated frame written when asked
// (overlay.hpp). Each image is analysed twice and the second timing is
// reported: the first call on a new size pays for page faults in freshly
// reserved buffers.
//
// Threading: the caller's thread.

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "tgboa/plan/plan_params.hpp"
#include "tgboa/report/input_error.hpp"
#include "tgboa/vision/otsu.hpp"
#include "tgboa/vision/vision_params.hpp"

namespace tgboa::report {

struct AnalyzeSettings {
  std::vector<std::string> images;  // paths, in order
  vision::VisionParams vision;
  plan::CameraParams camera;
  plan::PlanParams plan;
  int select_id = 0;         // fly this region (1-based); 0: the selection policy decides
  // The camera's roll and pitch for every image (vision.horizon: attitude);
  // none: a level camera.
  std::optional<vision::CameraAttitude> attitude;
  bool json = false;         // one JSON line per image instead of the text
  std::string overlay_path;  // PNG; empty: none; several images get -1, -2, ... suffixes
};

// Thrown when select_id is beyond the grid of an image.
class SelectError : public InputError {
 public:
  SelectError(int select_id, int region_count);
  [[nodiscard]] int select_id() const noexcept { return select_id_; }
  [[nodiscard]] int region_count() const noexcept { return region_count_; }

 private:
  int select_id_;
  int region_count_;
};

// Where image index (0-based) of count goes: base itself for one image,
// else base with "-<index + 1>" before the extension.
[[nodiscard]] std::string overlay_path(const std::string& base, std::size_t index, std::size_t count);

// Reports every image on out. Returns whether out is still good after the
// flush. Throws InputError naming the file (an image that cannot be read or
// has a size the grid rejects, an overlay that cannot be written) and
// SelectError; what was reported for earlier images stays on out.
[[nodiscard]] bool analyze_images(const AnalyzeSettings& settings, std::ostream& out);

}  // namespace tgboa::report
