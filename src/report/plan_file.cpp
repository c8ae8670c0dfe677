#include "tgboa/report/plan_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <fstream>

#include "tgboa/report/input_error.hpp"

namespace tgboa::report {

namespace {

Eigen::Vector3d json_vec3(const nlohmann::json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 3) throw InputError(what + ": expected [x, y, z]");
  Eigen::Vector3d v;
  for (std::size_t i = 0; i < 3; ++i) {
    if (!j[i].is_number()) throw InputError(what + ": expected [x, y, z] of numbers");
    v[static_cast<Eigen::Index>(i)] = j[i].get<double>();
    if (!std::isfinite(v[static_cast<Eigen::Index>(i)])) throw InputError(what + ": not finite");
  }
  return v;
}

}  // namespace

plan::ReferencePlan plan_from_analysis(const nlohmann::json& j, const plan::PlanParams& defaults,
                                       const std::string& name) {
  if (!j.is_object()) throw InputError(name + ": not a JSON object");
  const auto traj = j.find("trajectory");
  const auto selected = j.find("selected");
  const bool hold = traj == j.end() || traj->is_null() || (selected != j.end() && selected->is_null());
  if (hold) return plan::ReferencePlan::hold();
  if (!traj->is_object()) throw InputError(name + ": \"trajectory\" must be an object or null");
  const std::string where = name + ": trajectory.";
  plan::ReferencePlan p;
  p.kind = plan::ReferencePlan::Kind::kTrajectory;
  p.region = traj->value("region", 0);
  if (!traj->contains("vector_m")) throw InputError(where + "vector_m is missing");
  p.vector_m = json_vec3(traj->at("vector_m"), where + "vector_m");
  const Eigen::Vector3d origin =
      traj->contains("origin_m") ? json_vec3(traj->at("origin_m"), where + "origin_m") : Eigen::Vector3d::Zero();
  p.hold_s = defaults.hold_s;
  if (traj->contains("hold_s")) {
    const auto& h = traj->at("hold_s");
    if (!h.is_number() || !(h.get<double>() > 0.0) || h.get<double>() > 3600.0) {
      throw InputError(where + "hold_s must be a number in (0, 3600]");
    }
    p.hold_s = h.get<double>();
  }
  if (traj->contains("waypoints_m")) {
    const auto& w = traj->at("waypoints_m");
    if (!w.is_array() || w.empty() || w.size() > static_cast<std::size_t>(plan::kMaxWaypoints)) {
      throw InputError(fmt::format("{}waypoints_m must be a list of 1..{} points", where, plan::kMaxWaypoints));
    }
    p.waypoint_count = static_cast<int>(w.size());
    for (std::size_t i = 0; i < w.size(); ++i) {
      // Offsets from the plan's origin: the controller flies them from wherever the vehicle is.
      p.waypoints_m[i] = json_vec3(w[i], fmt::format("{}waypoints_m[{}]", where, i)) - origin;
    }
  } else {
    p = plan::ReferencePlan::from_vector(p.vector_m, defaults.waypoint_count, p.hold_s, p.region);
  }
  return p;
}

plan::ReferencePlan read_plan_file(const std::string& path, const plan::PlanParams& defaults) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open for reading");
  std::string line;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) break;
  }
  if (line.find_first_not_of(" \t\r") == std::string::npos) throw InputError(path + ": no JSON object in the file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": line 1 is not JSON (" + std::string(e.what()) + ")");
  }
  if (!j.is_object()) throw InputError(path + ": line 1 is not a JSON object");
  return plan_from_analysis(j, defaults, path);
}

}  // namespace tgboa::report
