#include "tgboa/demo/sweep_heatmap.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "tgboa/core/printable.hpp"

namespace tgboa::demo {

namespace {

using nlohmann::json;

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kLabelScale = 0.45;
constexpr double kValueScale = 0.6;
constexpr double kCountScale = 0.4;
constexpr int kCellHeightPx = 54;
constexpr int kMinCellWidthPx = 84;
constexpr int kMarginPx = 16;
constexpr int kPanelsPerRow = 3;
const cv::Scalar kInk(40, 40, 40);
const cv::Scalar kPaper(255, 255, 255);

int text_width(const std::string& s, double scale) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, 1, &baseline).width;
}

// Text centred on (cx, y baseline).
void centred(cv::Mat& img, const std::string& s, int cx, int y, double scale, const cv::Scalar& colour) {
  cv::putText(img, s, {cx - text_width(s, scale) / 2, y}, kFont, scale, colour, 1, cv::LINE_AA);
}

void left(cv::Mat& img, const std::string& s, int x, int y, double scale, const cv::Scalar& colour) {
  cv::putText(img, s, {x, y}, kFont, scale, colour, 1, cv::LINE_AA);
}

// Viridis: 256 colours, 0 dark blue to 255 yellow.
cv::Mat viridis() {
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
  cv::Mat lut;
  cv::applyColorMap(ramp, lut, cv::COLORMAP_VIRIDIS);
  return lut;
}

cv::Scalar colour_of(const cv::Mat& lut, double rate) {
  const int i = std::clamp(static_cast<int>(std::lround(rate * 255.0)), 0, 255);
  const cv::Vec3b c = lut.at<cv::Vec3b>(0, i);
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}

// Dark text on the bright end of the map, light text on the dark end.
cv::Scalar text_on(const cv::Scalar& bgr) {
  const double luma = 0.114 * bgr[0] + 0.587 * bgr[1] + 0.299 * bgr[2];
  return luma > 140.0 ? cv::Scalar(20, 20, 20) : cv::Scalar(250, 250, 250);
}

std::vector<std::string> strings(const json& j) { return j.get<std::vector<std::string>>(); }

}  // namespace

cv::Mat sweep_heatmap(const json& sweep, std::size_t profile) {
  const json& spec = sweep.at("spec");
  const json& axes = spec.at("axes");
  const json& result = sweep.at("results").at(profile);
  const json& cells = result.at("cells");
  const std::size_t n_axes = axes.size();
  const std::vector<std::string> xs = strings(axes.at(0).at("values"));
  const std::vector<std::string> ys = n_axes >= 2 ? strings(axes.at(1).at("values")) : std::vector<std::string>{""};
  const std::vector<std::string> ps = n_axes >= 3 ? strings(axes.at(2).at("values")) : std::vector<std::string>{""};
  const std::string x_key = axes.at(0).at("key").get<std::string>();
  const std::string y_key = n_axes >= 2 ? axes.at(1).at("key").get<std::string>() : "";
  const std::string p_key = n_axes >= 3 ? axes.at(2).at("key").get<std::string>() : "";
  const int nx = static_cast<int>(xs.size());
  const int ny = static_cast<int>(ys.size());
  const int np = static_cast<int>(ps.size());

  int cell_w = kMinCellWidthPx;
  for (const std::string& x : xs) cell_w = std::max(cell_w, text_width(x, kLabelScale) + 12);
  int y_label_w = 0;
  for (const std::string& y : ys) y_label_w = std::max(y_label_w, text_width(y, kLabelScale));
  y_label_w += n_axes >= 2 ? 12 : 0;
  const int header_h = n_axes >= 3 ? 26 : 4;
  const int grid_w = nx * cell_w;
  const int grid_h = ny * kCellHeightPx;
  int panel_title_w = 0;
  for (const std::string& v : ps) {
    if (n_axes >= 3) panel_title_w = std::max(panel_title_w, text_width(p_key + " = " + v, kLabelScale));
  }
  const int panel_w = std::max({y_label_w + grid_w, text_width(x_key, kLabelScale), panel_title_w}) + 2 * kMarginPx;
  const int panel_h = header_h + grid_h + 46;
  const int panel_cols = std::min(np, kPanelsPerRow);
  const int panel_rows = (np + kPanelsPerRow - 1) / kPanelsPerRow;
  const int title_h = 58;
  const int bar_w = 80;

  const std::string title = fmt::format("success rate: profile {}, {} world{} per cell (seeds {}..{})",
                                        result.at("profile").get<std::string>(), spec.at("worlds_per_cell").get<int>(),
                                        spec.at("worlds_per_cell").get<int>() == 1 ? "" : "s",
                                        spec.at("seeds")[0].get<std::uint32_t>(), spec.at("seeds")[1].get<std::uint32_t>());
  std::string subtitle = "across: " + x_key;
  if (n_axes >= 2) subtitle += "   down: " + y_key;
  if (n_axes >= 3) subtitle += "   one grid per " + p_key;
  const int width = std::max({kMarginPx + panel_cols * panel_w + bar_w, text_width(title, 0.6) + 2 * kMarginPx,
                              text_width(subtitle, kLabelScale) + 2 * kMarginPx});
  const int height = title_h + panel_rows * panel_h + kMarginPx;
  cv::Mat img(height, width, CV_8UC3, kPaper);
  left(img, title, kMarginPx, 24, 0.6, kInk);
  left(img, subtitle, kMarginPx, 46, kLabelScale, kInk);

  const cv::Mat lut = viridis();
  for (int p = 0; p < np; ++p) {
    const int ox = kMarginPx + (p % kPanelsPerRow) * panel_w;
    const int oy = title_h + (p / kPanelsPerRow) * panel_h;
    if (n_axes >= 3) left(img, p_key + " = " + ps[static_cast<std::size_t>(p)], ox, oy + 18, kLabelScale, kInk);
    const int gx = ox + y_label_w;
    const int gy = oy + header_h;
    for (int iy = 0; iy < ny; ++iy) {
      if (n_axes >= 2) {
        left(img, ys[static_cast<std::size_t>(iy)], ox, gy + iy * kCellHeightPx + kCellHeightPx / 2 + 5, kLabelScale,
             kInk);
      }
      for (int ix = 0; ix < nx; ++ix) {
        // Cells are row-major with the first key slowest.
        const auto index = static_cast<std::size_t>((ix * ny + iy) * np + p);
        const json& cell = cells.at(index);
        const double rate = cell.at("success_rate").get<double>();
        const cv::Rect r(gx + ix * cell_w, gy + iy * kCellHeightPx, cell_w, kCellHeightPx);
        const cv::Scalar fill = colour_of(lut, rate);
        cv::rectangle(img, r, fill, cv::FILLED);
        cv::rectangle(img, r, kPaper, 1);
        const cv::Scalar ink = text_on(fill);
        centred(img, fmt::format("{:.0f}%", 100.0 * rate), r.x + r.width / 2, r.y + 26, kValueScale, ink);
        centred(img, fmt::format("{}/{}", cell.at("successes").get<int>(), cell.at("worlds").get<int>()),
                r.x + r.width / 2, r.y + 44, kCountScale, ink);
      }
    }
    for (int ix = 0; ix < nx; ++ix) {
      centred(img, xs[static_cast<std::size_t>(ix)], gx + ix * cell_w + cell_w / 2, gy + grid_h + 18, kLabelScale,
              kInk);
    }
    centred(img, x_key, gx + grid_w / 2, gy + grid_h + 38, kLabelScale, kInk);
  }

  // The colour bar: 100 % at the top.
  const int bx = width - bar_w + 8;
  const int by = title_h + 4;
  const int bh = std::max(60, std::min(200, height - by - kMarginPx - 10));
  for (int i = 0; i < bh; ++i) {
    const double rate = 1.0 - static_cast<double>(i) / static_cast<double>(bh - 1);
    cv::line(img, {bx, by + i}, {bx + 16, by + i}, colour_of(lut, rate));
  }
  cv::rectangle(img, cv::Rect(bx, by, 17, bh), kInk, 1);
  for (const auto& [rate, label] : {std::pair{1.0, "100%"}, std::pair{0.5, "50%"}, std::pair{0.0, "0%"}}) {
    const int y = by + static_cast<int>(std::lround((1.0 - rate) * (bh - 1)));
    left(img, label, bx + 22, y + 5, kCountScale, kInk);
  }
  return img;
}

std::vector<std::string> write_sweep_heatmaps(const json& sweep, const std::string& dir) {
  std::vector<std::string> paths;
  const json& results = sweep.at("results");
  for (std::size_t p = 0; p < results.size(); ++p) {
    const std::string path = dir + "/heatmap-" + results[p].at("profile").get<std::string>() + ".png";
    bool ok = false;
    try {
      ok = cv::imwrite(path, sweep_heatmap(sweep, p));
    } catch (const cv::Exception& e) {
      throw std::runtime_error(core::printable(path) + ": cannot write (" + core::printable(e.what(), 200) + ")");
    }
    if (!ok) throw std::runtime_error(core::printable(path) + ": cannot write");
    paths.push_back(path);
  }
  return paths;
}

}  // namespace tgboa::demo
