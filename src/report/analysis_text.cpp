#include "tgboa/report/analysis_text.hpp"

#include <fmt/format.h>

#include <cstddef>

#include "tgboa/plan/equations.hpp"

namespace tgboa::report {

std::string region_list(const plan::FrameAnalysis& a, bool free) {
  std::string s;
  for (int i = 0; i < a.occupancy.region_count; ++i) {
    if (a.occupancy.is_free(i) != free) continue;
    s += (s.empty() ? "R" : " R") + std::to_string(i + 1);
  }
  return s.empty() ? "none" : s;
}

void print_analysis(std::ostream& out, const std::string& image_path, int width_px, int height_px,
                    const plan::FrameAnalyzer& analyzer, const plan::FrameAnalysis& a,
                    const vision::VisionParams& vision_params) {
  out << fmt::format("image: {} ({}x{})\n", image_path, width_px, height_px);
  const auto polarity = [](bool dark) { return dark ? "dark" : "bright"; };
  const auto fill = [](vision::BinarizeDecision::Fill f) {
    return f == vision::BinarizeDecision::Fill::kEmpty  ? ", below the contrast floor: none"
           : f == vision::BinarizeDecision::Fill::kFull ? ", below the contrast floor: all"
                                                        : "";
  };
  const vision::BinarizeDecision& d = a.decision;
  if (d.split_row_px == vision::BinarizeDecision::kNoSplit) {
    out << fmt::format("threshold: {} (Otsu, {} objects)\n", a.threshold, polarity(d.dark));
  } else {
    const std::string ground =
        d.ground.fill == vision::BinarizeDecision::Fill::kRows
            ? fmt::format("each {} against its median (k {}, floor {} levels)",
                          d.rows != nullptr && !d.rows->line_of_column.empty() ? "line along the horizon" : "row",
                          vision_params.row_median_k, vision_params.row_median_floor_levels)
            : fmt::format("{} (Otsu, {} objects{})", d.ground.threshold, polarity(d.ground.dark), fill(d.ground.fill));
    // A tilted horizon by the rows where it meets the frame's left and right edges.
    const auto edge_row = [&d](double u_px) {
      return -(d.horizon.up0 + d.horizon.up_per_x * u_px) / d.horizon.up_per_y - 0.5;
    };
    const std::string where =
        !d.tilted() ? fmt::format("row {}", d.split_row_px)
        : d.horizon.up_per_y != 0.0
            ? fmt::format("the horizon from row {:.1f} (left) to {:.1f} (right)", edge_row(0.0), edge_row(width_px))
            : std::string("a vertical horizon");
    const std::string across =
        d.continuation_levels > 0
            ? fmt::format("; objects at the horizon continue across it within {} levels", d.continuation_levels)
            : std::string();
    out << fmt::format("threshold: sky {} (Otsu, {} objects{}) above {}; ground {}{}\n", d.threshold,
                       polarity(d.dark), fill(d.fill), where, ground, across);
  }
  const auto& objects = a.components.objects;
  out << fmt::format("objects: {}", a.occupancy.kept_objects);
  if (static_cast<int>(objects.size()) > a.occupancy.kept_objects) {
    out << fmt::format(" ({} below {} px ignored)", static_cast<int>(objects.size()) - a.occupancy.kept_objects,
                       vision_params.min_object_area_px);
  }
  out << "\n";
  constexpr std::size_t kMaxListed = 20;
  std::size_t listed = 0;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (!analyzer.correlator().kept(static_cast<int>(i))) continue;
    if (listed == 0) out << fmt::format("  {:>4}  {:>8}  {:<24}  {}\n", "#", "area_px", "bbox [x, y, w, h]", "centroid [u, v]");
    if (++listed > kMaxListed) {
      out << fmt::format("  ... {} more (see --json)\n", a.occupancy.kept_objects - static_cast<int>(kMaxListed));
      break;
    }
    const auto& o = objects[i];
    out << fmt::format("  {:>4}  {:>8}  {:<24}  [{:.1f}, {:.1f}]\n", listed, o.area_px,
                       fmt::format("[{}, {}, {}, {}]", o.left_px, o.top_px, o.width_px, o.height_px), o.centroid_u_px,
                       o.centroid_v_px);
  }
  out << "free:    " << region_list(a, true) << "\n";
  out << "blocked: " << region_list(a, false) << "\n";
  if (a.occupancy.free_count > 0) {
    out << fmt::format("\n  {:<5} {:<40} {:<36} {}\n", "Region", "Vector equation (m)", "Parametric equations (m)",
                       "Symmetric equations (m)");
    for (int i = 0; i < a.occupancy.region_count; ++i) {
      if (!a.occupancy.is_free(i)) continue;
      const auto t = analyzer.planner().trajectory_to(i, Eigen::Vector3d::Zero());
      const bool chosen = a.plan.kind == plan::PlanKind::kGo && a.plan.selected_index == i;
      out << fmt::format("{} {:<5} {:<40} {:<36} {}\n", chosen ? "*" : " ", "R" + std::to_string(i + 1),
                         plan::vector_equation(t), plan::parametric_equations(t), plan::symmetric_equations(t));
    }
  }
  out << "\n";
  if (a.plan.kind == plan::PlanKind::kGo) {
    const auto& t = a.plan.trajectory;
    out << fmt::format("selected: R{} ({}), goal angle {:.1f} deg, cost {:.4f}\n", a.plan.selected_id(),
                       plan::to_string(a.plan.reason),
                       analyzer.planner().selector().goal_angle_rad(a.plan.selected_index) * 180.0 / 3.14159265358979,
                       a.plan.cost);
    out << "reference:";
    for (int i = 0; i < t.waypoint_count; ++i) {
      const auto& w = t.waypoints_m[static_cast<std::size_t>(i)];
      out << fmt::format(" ({}, {}, {})", plan::format_metres(w.x()), plan::format_metres(w.y()),
                         plan::format_metres(w.z()));
    }
    out << fmt::format(", each held {} s\n", t.hold_s);
  } else {
    out << fmt::format("selected: none, HOLD ({})\n", plan::to_string(a.plan.reason));
  }
  out << fmt::format("timing: binarize {:.0f} us, label {:.0f} us, correlate {:.0f} us, plan {:.0f} us, total {:.0f} us"
                     " (paper: 21-28 ms in MATLAB)\n",
                     a.timing_us.binarize, a.timing_us.label, a.timing_us.correlate, a.timing_us.plan,
                     a.timing_us.total);
}

}  // namespace tgboa::report
