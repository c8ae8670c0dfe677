#pragma once
// The controller CSV: one schema for every writer (the pipeline's
// control.csv of `tgboa live/replay/demo`, and `tgboa simulate --csv`);
// read by tools/plot_flight.py and tools/plot_world.py; documented in
// docs/controller.md.
//
//   t        s      time at the start of the control step
//   x,y,z    m      position (world FLU)
//   phi,theta,psi   rad  roll, pitch, yaw
//   x_ref,y_ref,z_ref,psi_ref  the reference the controller tracked
//   u1..u4          thrust [N], roll and pitch differentials [N], yaw torque [N m]
//   w1..w4   rad/s  rotor speeds
//   region          the plan's region (1..13; 0: none / a plain vector)
//   mode            waiting, flying, holding, stale, escaping, failsafe
//
// Formatting is fixed ({:.3f} time, {:.6f} states and inputs, {:.2f} rotor
// speeds), so runs compare byte for byte. append_control_csv_row() does not
// allocate once `out` has room for a row (about 200 bytes).

#include <array>
#include <fstream>
#include <string>
#include <string_view>

namespace tgboa::flight {

inline constexpr std::string_view kControlCsvHeader =
    "t,x,y,z,phi,theta,psi,x_ref,y_ref,z_ref,psi_ref,u1,u2,u3,u4,w1,w2,w3,w4,region,mode\n";

struct ControlCsvRow {
  double t_s = 0.0;
  std::array<double, 3> p_m{};
  std::array<double, 3> euler_rad{};
  std::array<double, 3> p_ref_m{};
  double psi_ref_rad = 0.0;
  std::array<double, 4> u{};
  std::array<double, 4> w_rad_s{};
  int region = 0;
  const char* mode = "flying";
};

// Appends one line (with its '\n') to `out`.
void append_control_csv_row(std::string& out, const ControlCsvRow& row);

// A buffered controller CSV file (header written on open), for off-line
// writers that produce rows faster than a disk takes them one by one.
// Single-threaded. open() and close() throw std::runtime_error naming the path.
class ControlCsvFile {
 public:
  explicit ControlCsvFile(const std::string& path);
  void row(const ControlCsvRow& r);
  // Flushes and closes; throws if anything failed to write.
  void close();

 private:
  void flush();
  std::string path_;
  std::ofstream out_;
  std::string buffer_;
};

}  // namespace tgboa::flight
