#include "tgboa/report/overlay.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <string>

namespace tgboa::report {

namespace {
const cv::Scalar kFreeBgr(255, 90, 0);      // blue
const cv::Scalar kBlockedBgr(0, 0, 230);    // red
const cv::Scalar kObjectBgr(0, 220, 0);     // green
const cv::Scalar kSelectedBgr(0, 255, 255); // yellow
const cv::Scalar kBorderBgr(255, 255, 255);
}  // namespace

cv::Mat draw_overlay(const cv::Mat& gray, const plan::FrameAnalyzer& analyzer, const plan::FrameAnalysis& analysis) {
  cv::Mat base;
  cv::cvtColor(gray, base, cv::COLOR_GRAY2BGR);
  const vision::RegionGrid& grid = analyzer.grid();
  const double scale = std::max(0.4, gray.cols / 1000.0);
  const int thick = std::max(1, gray.cols / 400);

  cv::Mat tint = base.clone();
  for (const vision::Region& r : grid.regions()) {
    const bool free = analysis.occupancy.is_free(r.id - 1);
    cv::rectangle(tint, cv::Rect(r.rect.x_px, r.rect.y_px, r.rect.width_px, r.rect.height_px),
                  free ? kFreeBgr : kBlockedBgr, cv::FILLED);
  }
  cv::Mat out;
  cv::addWeighted(base, 0.7, tint, 0.3, 0.0, out);

  for (const vision::Region& r : grid.regions()) {
    const cv::Rect rect(r.rect.x_px, r.rect.y_px, r.rect.width_px, r.rect.height_px);
    cv::rectangle(out, rect, kBorderBgr, thick);
    const bool free = analysis.occupancy.is_free(r.id - 1);
    const cv::Point centre(static_cast<int>(r.centre_u_px), static_cast<int>(r.centre_v_px));
    cv::circle(out, centre, 4 * thick, free ? kFreeBgr : kBlockedBgr, cv::FILLED);
    cv::putText(out, "R" + std::to_string(r.id), cv::Point(rect.x + 4 * thick, rect.y + static_cast<int>(18 * scale / 0.64)),
                cv::FONT_HERSHEY_SIMPLEX, scale, kBorderBgr, thick, cv::LINE_AA);
  }

  const auto& objects = analysis.components.objects;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (!analyzer.correlator().kept(static_cast<int>(i))) continue;
    const vision::ObjectStats& o = objects[i];
    cv::rectangle(out, cv::Rect(o.left_px, o.top_px, o.width_px, o.height_px), kObjectBgr, thick);
    const cv::Point c(static_cast<int>(o.centroid_u_px + 0.5), static_cast<int>(o.centroid_v_px + 0.5));
    cv::drawMarker(out, c, kObjectBgr, cv::MARKER_CROSS, 10 * thick, thick);
  }

  if (analysis.plan.kind == plan::PlanKind::kGo) {
    const vision::Region& r = grid.region(analysis.plan.selected_index);
    const cv::Point centre(static_cast<int>(r.centre_u_px), static_cast<int>(r.centre_v_px));
    const cv::Point image_centre(gray.cols / 2, gray.rows / 2);
    if (centre != image_centre) cv::arrowedLine(out, image_centre, centre, kSelectedBgr, 2 * thick, cv::LINE_AA, 0, 0.08);
    cv::circle(out, centre, 10 * thick, kSelectedBgr, 2 * thick, cv::LINE_AA);
    cv::putText(out, "f" + std::to_string(r.id), centre + cv::Point(12 * thick, -12 * thick), cv::FONT_HERSHEY_SIMPLEX,
                scale * 1.2, kSelectedBgr, thick + 1, cv::LINE_AA);
  } else {
    cv::putText(out, "HOLD: no free region", cv::Point(10, gray.rows - 12), cv::FONT_HERSHEY_SIMPLEX, scale * 1.2,
                kSelectedBgr, thick + 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace tgboa::report
