#pragma once
// Reading still images for analysis. Colour files become gray with the
// standard luma weights (ITU-R BT.601: 0.299 R + 0.587 G + 0.114 B, OpenCV's
// cvtColor); 16-bit files are scaled to 8 bits. Throws InputError with the
// path when a file is missing or cannot be decoded.

#include <opencv2/core.hpp>
#include <string>

namespace tgboa::report {

[[nodiscard]] cv::Mat read_gray_image(const std::string& path);

}  // namespace tgboa::report
