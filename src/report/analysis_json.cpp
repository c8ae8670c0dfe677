#include "tgboa/report/analysis_json.hpp"

#include <cstddef>

#include "tgboa/plan/equations.hpp"

namespace tgboa::report {

nlohmann::json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json analysis_json(const std::string& image_path, int width_px, int height_px,
                             const plan::FrameAnalyzer& analyzer, const plan::FrameAnalysis& a) {
  using nlohmann::json;
  json j;
  j["image"] = {{"path", image_path}, {"width", width_px}, {"height", height_px}};
  j["threshold"] = a.threshold;
  json objects = json::array();
  for (std::size_t i = 0; i < a.components.objects.size(); ++i) {
    if (!analyzer.correlator().kept(static_cast<int>(i))) continue;
    const auto& o = a.components.objects[i];
    objects.push_back({{"area", o.area_px},
                       {"bbox", {o.left_px, o.top_px, o.width_px, o.height_px}},
                       {"centroid", {o.centroid_u_px, o.centroid_v_px}}});
  }
  j["objects"] = objects;
  j["ignored_objects"] = static_cast<int>(a.components.objects.size()) - a.occupancy.kept_objects;
  json regions = json::array();
  json free_ids = json::array();
  json blocked_ids = json::array();
  json trajectories = json::array();
  const auto& grid = analyzer.grid();
  for (int i = 0; i < grid.region_count(); ++i) {
    const auto& r = grid.region(i);
    const bool free = a.occupancy.is_free(i);
    regions.push_back({{"id", r.id},
                       {"rect", {r.rect.x_px, r.rect.y_px, r.rect.width_px, r.rect.height_px}},
                       {"centre_px", {r.centre_u_px, r.centre_v_px}},
                       {"overlap_px", a.occupancy.overlap_px[static_cast<std::size_t>(i)]},
                       {"free", free},
                       {"target_m", vec_json(analyzer.planner().target_m(i))},
                       {"goal_angle_rad", analyzer.planner().selector().goal_angle_rad(i)},
                       {"cost", analyzer.planner().selector().cost(i)}});
    (free ? free_ids : blocked_ids).push_back(r.id);
    if (free) {
      const auto t = analyzer.planner().trajectory_to(i, Eigen::Vector3d::Zero());
      trajectories.push_back({{"region", r.id},
                              {"vector_m", vec_json(t.vector_m)},
                              {"vector", plan::vector_equation(t)},
                              {"parametric", plan::parametric_equations(t)},
                              {"symmetric", plan::symmetric_equations(t)}});
    }
  }
  j["regions"] = regions;
  j["free"] = free_ids;
  j["blocked"] = blocked_ids;
  j["trajectories"] = trajectories;
  j["select_reason"] = plan::to_string(a.plan.reason);
  if (a.plan.kind == plan::PlanKind::kGo) {
    const auto& t = a.plan.trajectory;
    json waypoints = json::array();
    for (int i = 0; i < t.waypoint_count; ++i) waypoints.push_back(vec_json(t.waypoints_m[static_cast<std::size_t>(i)]));
    j["selected"] = a.plan.selected_id();
    j["trajectory"] = {{"region", t.region_id},
                       {"origin_m", vec_json(t.origin_m)},
                       {"vector_m", vec_json(t.vector_m)},
                       {"waypoints_m", waypoints},
                       {"hold_s", t.hold_s}};
  } else {
    j["selected"] = nullptr;
    j["trajectory"] = nullptr;
  }
  j["timing_us"] = {{"binarize", a.timing_us.binarize},
                    {"label", a.timing_us.label},
                    {"correlate", a.timing_us.correlate},
                    {"plan", a.timing_us.plan},
                    {"total", a.timing_us.total}};
  return j;
}

}  // namespace tgboa::report
