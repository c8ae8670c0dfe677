#pragma once
// Text forms of a straight trajectory as the paper prints them (Tables 3-5):
// vector (eq. 3), parametric (eq. 4) and symmetric (eq. 5). A zero component
// of v has no ratio in the symmetric form; it becomes "y = y0" instead (the
// paper's R1 row "x/10 = y/0 = z/0" divides by zero). Off the hot path.

#include <string>

#include "tgboa/plan/line_trajectory.hpp"

namespace tgboa::plan {

// Rounds to 3 decimals and drops trailing zeros: 10, 2.4, 0.613, -1.838.
[[nodiscard]] std::string format_metres(double value_m);

[[nodiscard]] std::string vector_equation(const LineTrajectory& t);      // f7 = (0, 0, 0) + t(10, 2.4, 0.613)
[[nodiscard]] std::string parametric_equations(const LineTrajectory& t); // x = 10t, y = 2.4t, z = 0.613t
[[nodiscard]] std::string symmetric_equations(const LineTrajectory& t);  // x/10 = y/2.4 = z/0.613

}  // namespace tgboa::plan
