#include "tgboa/plan/equations.hpp"

#include <fmt/format.h>

#include <cmath>
#include <vector>

namespace tgboa::plan {

namespace {

constexpr double kZeroM = 5e-4;  // below the printed precision: shown as 0
constexpr const char* kAxis[3] = {"x", "y", "z"};

bool is_zero(double v) { return std::abs(v) < kZeroM; }

// "x" or "(x - 1.5)" or "(x + 2)"
std::string offset_term(int axis, double origin) {
  if (is_zero(origin)) return kAxis[axis];
  return fmt::format("({} {} {})", kAxis[axis], origin < 0 ? "+" : "-", format_metres(std::abs(origin)));
}

}  // namespace

std::string format_metres(double value_m) {
  if (is_zero(value_m)) return "0";
  std::string s = fmt::format("{:.3f}", value_m);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

std::string vector_equation(const LineTrajectory& t) {
  return fmt::format("f{} = ({}, {}, {}) + t({}, {}, {})", t.region_id, format_metres(t.origin_m.x()),
                     format_metres(t.origin_m.y()), format_metres(t.origin_m.z()), format_metres(t.vector_m.x()),
                     format_metres(t.vector_m.y()), format_metres(t.vector_m.z()));
}

std::string parametric_equations(const LineTrajectory& t) {
  std::string out;
  for (int i = 0; i < 3; ++i) {
    const double o = t.origin_m[i];
    const double v = t.vector_m[i];
    std::string rhs;
    if (is_zero(v)) {
      rhs = format_metres(o);
    } else if (is_zero(o)) {
      rhs = format_metres(v) + "t";
    } else {
      rhs = fmt::format("{} {} {}t", format_metres(o), v < 0 ? "-" : "+", format_metres(std::abs(v)));
    }
    if (!out.empty()) out += ", ";
    out += fmt::format("{} = {}", kAxis[i], rhs);
  }
  return out;
}

std::string symmetric_equations(const LineTrajectory& t) {
  std::vector<std::string> ratios;
  std::vector<std::string> fixed;
  for (int i = 0; i < 3; ++i) {
    if (is_zero(t.vector_m[i])) {
      fixed.push_back(fmt::format("{} = {}", kAxis[i], format_metres(t.origin_m[i])));
    } else {
      ratios.push_back(fmt::format("{}/{}", offset_term(i, t.origin_m[i]), format_metres(t.vector_m[i])));
    }
  }
  std::string out;
  if (ratios.size() >= 2) {
    for (std::size_t k = 0; k < ratios.size(); ++k) out += (k ? " = " : "") + ratios[k];
  }
  for (const auto& f : fixed) out += (out.empty() ? "" : ", ") + f;
  // With a single non-zero component there is no ratio to equate: the line
  // is the two fixed coordinates and the free one is said to be free.
  if (ratios.size() == 1) {
    for (int i = 0; i < 3; ++i) {
      if (!is_zero(t.vector_m[i])) out += fmt::format(" ({} free)", kAxis[i]);
    }
  }
  if (ratios.empty()) out += " (a point)";
  return out;
}

}  // namespace tgboa::plan
