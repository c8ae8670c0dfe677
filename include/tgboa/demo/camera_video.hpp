#pragma once
// The annotated camera view of a closed-loop flight (tgboa demo --out): the
// frames the pipeline saw, with the region grid, the region being flown
// framed, and time, distance to goal and flight mode written in, encoded to
// H.264 in Matroska (ingest::VideoFileWriter).
//
// Threading: one thread (the one that renders the frames).

#include <opencv2/core.hpp>
#include <string>

#include "tgboa/ingest/video_file_writer.hpp"
#include "tgboa/pipeline/vehicle_feedback.hpp"
#include "tgboa/vision/region_grid.hpp"

namespace tgboa::demo {

class CameraVideo {
 public:
  // Throws core::ConfigError when the file cannot be created.
  CameraVideo(const std::string& path, int width_px, int height_px, int fps, int grid_rows, int grid_cols);

  // One camera frame rendered from v; pts_ns increasing.
  void add(const cv::Mat& gray, const pipeline::VehicleSnapshot& v, double distance_to_goal_m, std::int64_t pts_ns);
  // Finalises the file; returns its error, if any.
  ingest::Status finish();
  [[nodiscard]] std::uint64_t frames() const noexcept { return frames_; }

 private:
  ingest::VideoFileWriter writer_;
  vision::RegionGrid grid_;
  cv::Mat canvas_;
  std::uint64_t frames_ = 0;
};

}  // namespace tgboa::demo
