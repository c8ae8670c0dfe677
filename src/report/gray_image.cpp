#include "tgboa/report/gray_image.hpp"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tgboa/report/input_error.hpp"

namespace tgboa::report {

cv::Mat read_gray_image(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": no such image file");
  cv::Mat raw;
  try {
    raw = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot decode image (" + e.msg + ")");
  }
  if (raw.empty()) throw InputError(path + ": cannot decode image (unknown or corrupt format)");
  cv::Mat eight_bit;
  if (raw.depth() == CV_8U) {
    eight_bit = raw;
  } else if (raw.depth() == CV_16U) {
    raw.convertTo(eight_bit, CV_8U, 1.0 / 257.0);
  } else {
    throw InputError(path + ": unsupported pixel depth (8- or 16-bit images only)");
  }
  cv::Mat gray;
  switch (eight_bit.channels()) {
    case 1: gray = eight_bit; break;
    case 3: cv::cvtColor(eight_bit, gray, cv::COLOR_BGR2GRAY); break;
    case 4: cv::cvtColor(eight_bit, gray, cv::COLOR_BGRA2GRAY); break;
    default: throw InputError(path + ": unsupported channel count " + std::to_string(eight_bit.channels()));
  }
  return gray;
}

}  // namespace tgboa::report
