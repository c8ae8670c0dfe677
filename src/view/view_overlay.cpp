#include "tgboa/view/view_overlay.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace tgboa::view {

namespace {
// Every mark is white over a black stroke two pixels wider, so it reads on a
// bright sky and on dark ground alike.
const cv::Scalar kInk(255);
const cv::Scalar kStroke(0);
constexpr double kBlockedGain = 0.5;  // shading keeps the scene visible under it

cv::Rect rect_of(const vision::PixelRect& r) { return {r.x_px, r.y_px, r.width_px, r.height_px}; }
cv::Point centre_of(const vision::Region& r) {
  return {static_cast<int>(r.centre_u_px), static_cast<int>(r.centre_v_px)};
}

void stroked_line(cv::Mat& img, cv::Point a, cv::Point b, int line_px) {
  cv::line(img, a, b, kStroke, line_px + 2, cv::LINE_8);
  cv::line(img, a, b, kInk, line_px, cv::LINE_8);
}
}  // namespace

ViewAnnotation annotation_of(const pipeline::FrameRecord& record) noexcept {
  ViewAnnotation a;
  a.seq = record.seq;
  a.region_count = record.region_count;
  a.free_bits = record.free_bits;
  a.flown = record.flown;
  return a;
}

int view_line_px(int width_px) noexcept { return std::max(1, width_px / 320); }

cv::Rect view_text_band(int width_px, int height_px) noexcept {
  const int band_px = std::min(height_px, 28);
  return {0, height_px - band_px, width_px, band_px};
}

void draw_view_overlay(cv::Mat& gray, const vision::RegionGrid& grid, const ViewAnnotation& a) {
  if (gray.type() != CV_8UC1 || gray.cols != grid.width_px() || gray.rows != grid.height_px()) {
    throw std::invalid_argument("draw_view_overlay: the frame must be 8-bit gray of the grid's size");
  }
  const int line_px = view_line_px(gray.cols);

  for (const vision::Region& r : grid.regions()) {
    if (a.is_free(r.id - 1)) continue;
    cv::Mat roi = gray(rect_of(r.rect));
    roi.convertTo(roi, -1, kBlockedGain, 0.0);
    const cv::Point tl(r.rect.x_px, r.rect.y_px);
    const cv::Point br(r.rect.x_px + r.rect.width_px - 1, r.rect.y_px + r.rect.height_px - 1);
    stroked_line(gray, tl, br, line_px);
    stroked_line(gray, {br.x, tl.y}, {tl.x, br.y}, line_px);
  }
  // Borders after the crosses, so every region's outline stays whole.
  for (const vision::Region& r : grid.regions()) cv::rectangle(gray, rect_of(r.rect), kStroke, line_px + 2);
  for (const vision::Region& r : grid.regions()) cv::rectangle(gray, rect_of(r.rect), kInk, line_px);

  if (a.flown > 0 && a.flown <= grid.region_count()) {
    const vision::Region& r = grid.region(a.flown - 1);
    const int inset_px = 3 * line_px;
    const cv::Rect box(r.rect.x_px + inset_px, r.rect.y_px + inset_px, r.rect.width_px - 2 * inset_px,
                       r.rect.height_px - 2 * inset_px);
    if (box.width > 0 && box.height > 0) {
      cv::rectangle(gray, box, kStroke, 2 * line_px + 2);
      cv::rectangle(gray, box, kInk, 2 * line_px);
    }
    const cv::Point from(gray.cols / 2, gray.rows / 2);
    const cv::Point to = centre_of(r);
    // R1's centre is the image centre: its frame alone says "straight on".
    if (to != from) {
      cv::arrowedLine(gray, from, to, kStroke, 2 * line_px + 2, cv::LINE_8, 0, 0.15);
      cv::arrowedLine(gray, from, to, kInk, 2 * line_px, cv::LINE_8, 0, 0.15);
    }
  }

  const std::string text =
      fmt::format("#{}  {}  {}{}{}", a.seq, a.has_mode ? pipeline::to_string(a.mode) : "-",
                  a.flown > 0 ? fmt::format("R{}", a.flown) : std::string("HOLD"), a.note.empty() ? "" : "  ",
                  a.note);
  const cv::Rect band = view_text_band(gray.cols, gray.rows);
  const cv::Point at(band.x + 6, band.y + band.height - 8);
  cv::putText(gray, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, kStroke, 3, cv::LINE_8);
  cv::putText(gray, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, kInk, 1, cv::LINE_8);
}

}  // namespace tgboa::view
