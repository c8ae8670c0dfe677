#pragma once
// The one conversion from a cv::Mat to the core::GrayView the algorithms read.
// Header only, in its own target (tgboa_vision_cv), so tgboa_core and
// tgboa_vision stay free of OpenCV; link tgboa_vision_cv to use it.
// Thread safety: a pure function; the view borrows the Mat's pixels, so the
// Mat (or its parent, for a ROI) must outlive it and not be reallocated.

#include <cstddef>
#include <opencv2/core/mat.hpp>
#include <stdexcept>

#include "tgboa/core/gray_view.hpp"

namespace tgboa::vision {

// A view of an 8-bit single-channel 2-D image, continuous or not: the stride
// is the Mat's row step, so a ROI keeps its parent's stride. An empty Mat
// gives an empty view. Throws std::invalid_argument for any other type or for
// more than two dimensions (a caller's bug, like a non-gray frame handed to a
// frame source); never throws for a CV_8UC1 image, so hot paths may use it.
[[nodiscard]] inline core::GrayView gray_view_of(const cv::Mat& m) {
  if (!m.empty() && (m.dims != 2 || m.type() != CV_8UC1)) {
    throw std::invalid_argument("gray_view_of: the image must be 8-bit single-channel 2-D (CV_8UC1)");
  }
  return core::GrayView{m.data, m.cols, m.rows, static_cast<std::ptrdiff_t>(m.step[0])};
}

}  // namespace tgboa::vision
