#pragma once
// One frame's analysis as the text `tgboa analyze` prints: threshold, the
// kept objects (at most 20 listed), free and blocked regions, the trajectory
// table of the paper's Tables 3-5 with the selected row starred, the
// selection with its reference points, and the stage timings.

#include <ostream>
#include <string>

#include "tgboa/plan/frame_analyzer.hpp"
#include "tgboa/vision/vision_params.hpp"

namespace tgboa::report {

// "R2 R3 R7" for the free (or the blocked) regions, "none" when there are none.
[[nodiscard]] std::string region_list(const plan::FrameAnalysis& analysis, bool free);

// vision_params: the settings analyzer was built with (polarity and minimum area are quoted).
void print_analysis(std::ostream& out, const std::string& image_path, int width_px, int height_px,
                    const plan::FrameAnalyzer& analyzer, const plan::FrameAnalysis& analysis,
                    const vision::VisionParams& vision_params);

}  // namespace tgboa::report
