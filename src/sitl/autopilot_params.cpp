#include "tgboa/sitl/autopilot_params.hpp"

#include <string>

#include <string_view>

namespace tgboa::sitl {

namespace {

// Checks every value against the range its visit() table declares, so the
// table stays the one place a range is written.
struct RangeCheck {
  void integer(std::string_view key, int value, core::IntRange range, std::string_view unit, std::string_view) const {
    core::check_range(core::join_key("sitl", key), static_cast<long long>(value), range, unit);
  }
  void real(std::string_view key, double value, core::RealRange range, std::string_view unit, std::string_view) const {
    core::check_range(core::join_key("sitl", key), value, range, unit);
  }
  void flag(std::string_view, bool, std::string_view) const {}
  void text(std::string_view, const std::string&, std::string_view) const {}
};

}  // namespace

void AutopilotParams::validate() const {
  RangeCheck check;
  AutopilotParams copy = *this;  // visit() takes its members by reference
  copy.visit(check);
}

}  // namespace tgboa::sitl
