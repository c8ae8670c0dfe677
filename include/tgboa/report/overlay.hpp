#pragma once
// The annotated frame of the paper's Figures 3c / 6a: region borders, free
// regions tinted blue and blocked ones red, region centres, object boxes and
// centroids, and the selected target marked. Off the hot path.

#include <opencv2/core.hpp>

#include "tgboa/plan/frame_analyzer.hpp"

namespace tgboa::report {

// Returns a BGR picture of gray annotated with analysis.
[[nodiscard]] cv::Mat draw_overlay(const cv::Mat& gray, const plan::FrameAnalyzer& analyzer,
                                   const plan::FrameAnalysis& analysis);

}  // namespace tgboa::report
