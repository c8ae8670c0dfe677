#include "tgboa/demo/camera_video.hpp"

#include <fmt/format.h>

#include <opencv2/imgproc.hpp>

#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::demo {

namespace {
ingest::VideoFileWriter::Settings settings_for(int width_px, int height_px, int fps) {
  ingest::VideoFileWriter::Settings s;
  s.width_px = width_px;
  s.height_px = height_px;
  s.fps = fps;
  s.bitrate_kbps = 4000;
  return s;
}
}  // namespace

CameraVideo::CameraVideo(const std::string& path, int width_px, int height_px, int fps, int grid_rows, int grid_cols)
    : writer_(ingest::VideoFileWriter::open(path, settings_for(width_px, height_px, fps))),
      grid_(width_px, height_px, grid_rows, grid_cols) {}

void CameraVideo::add(const cv::Mat& gray, const pipeline::VehicleSnapshot& v, double distance_to_goal_m,
                      std::int64_t pts_ns) {
  gray.copyTo(canvas_);
  for (int i = 0; i < grid_.region_count(); ++i) {
    const vision::PixelRect& r = grid_.region(i).rect;
    cv::rectangle(canvas_, cv::Rect(r.x_px, r.y_px, r.width_px, r.height_px), cv::Scalar(110), 1);
    cv::putText(canvas_, fmt::format("R{}", i + 1), cv::Point(r.x_px + 4, r.y_px + 16), cv::FONT_HERSHEY_PLAIN, 1.0,
                cv::Scalar(150), 1);
  }
  if (v.region > 0 && v.region <= grid_.region_count()) {
    const vision::PixelRect& r = grid_.region(v.region - 1).rect;
    const cv::Rect box(r.x_px + 2, r.y_px + 2, r.width_px - 4, r.height_px - 4);
    cv::rectangle(canvas_, box, cv::Scalar(0), 5);
    cv::rectangle(canvas_, box, cv::Scalar(255), 2);
  }
  const std::string text = fmt::format("t {:5.1f} s  goal {:5.1f} m  {} R{}", v.t_s, distance_to_goal_m,
                                       pipeline::to_string(v.mode), v.region);
  const cv::Point at(8, canvas_.rows - 10);
  cv::putText(canvas_, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0), 4);
  cv::putText(canvas_, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255), 1);
  if (writer_.push(vision::gray_view_of(canvas_), pts_ns)) ++frames_;
}

ingest::Status CameraVideo::finish() { return writer_.finish(); }

}  // namespace tgboa::demo
