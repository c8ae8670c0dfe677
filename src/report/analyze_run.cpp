#include "tgboa/report/analyze_run.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "tgboa/plan/frame_analyzer.hpp"
#include "tgboa/report/analysis_json.hpp"
#include "tgboa/report/analysis_text.hpp"
#include "tgboa/report/gray_image.hpp"
#include "tgboa/report/overlay.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::report {

SelectError::SelectError(int select_id, int region_count)
    : InputError(fmt::format("region {} selected: the grid has only {} regions", select_id, region_count)),
      select_id_(select_id),
      region_count_(region_count) {}

std::string overlay_path(const std::string& base, std::size_t index, std::size_t count) {
  if (count == 1) return base;
  const std::filesystem::path p(base);
  return (p.parent_path() / (p.stem().string() + "-" + std::to_string(index + 1) + p.extension().string())).string();
}

bool analyze_images(const AnalyzeSettings& settings, std::ostream& out) {
  plan::FrameAnalyzer analyzer(settings.vision, settings.camera, settings.plan);
  const std::size_t count = settings.images.size();
  for (std::size_t n = 0; n < count; ++n) {
    const std::string& path = settings.images[n];
    const cv::Mat gray = read_gray_image(path);
    const core::GrayView view = vision::gray_view_of(gray);
    try {
      analyzer.prepare(gray.cols, gray.rows);
    } catch (const std::invalid_argument& e) {
      throw InputError(path + ": " + e.what());
    }
    if (settings.select_id > analyzer.grid().region_count()) {
      throw SelectError(settings.select_id, analyzer.grid().region_count());
    }
    // Analyse twice and report the second timing (see the header).
    const vision::CameraAttitude* attitude = settings.attitude ? &*settings.attitude : nullptr;
    analyzer.analyze(view, settings.select_id, -1, attitude);
    const plan::FrameAnalysis& a = analyzer.analyze(view, settings.select_id, -1, attitude);
    if (settings.json) {
      out << analysis_json(path, gray.cols, gray.rows, analyzer, a).dump() << "\n";
    } else {
      if (n > 0) out << "\n";
      print_analysis(out, path, gray.cols, gray.rows, analyzer, a, settings.vision);
    }
    if (!settings.overlay_path.empty()) {
      const std::string out_path = overlay_path(settings.overlay_path, n, count);
      bool ok = false;
      try {
        ok = cv::imwrite(out_path, draw_overlay(gray, analyzer, a));
      } catch (const cv::Exception& e) {
        throw InputError(out_path + ": cannot write overlay (" + e.msg + ")");
      }
      if (!ok) throw InputError(out_path + ": cannot write overlay");
      if (!settings.json) out << "overlay: " << out_path << "\n";
    }
  }
  out.flush();
  return static_cast<bool>(out);
}

}  // namespace tgboa::report
