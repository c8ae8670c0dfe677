#include "tgboa/flight/control_csv.hpp"

#include <fmt/format.h>

#include <iterator>
#include <stdexcept>

namespace tgboa::flight {

namespace {
constexpr std::size_t kChunk = std::size_t{1} << 20;
}  // namespace

void append_control_csv_row(std::string& out, const ControlCsvRow& r) {
  fmt::format_to(std::back_inserter(out),
                 "{:.3f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},"
                 "{:.2f},{:.2f},{:.2f},{:.2f},{},{}\n",
                 r.t_s, r.p_m[0], r.p_m[1], r.p_m[2], r.euler_rad[0], r.euler_rad[1], r.euler_rad[2], r.p_ref_m[0],
                 r.p_ref_m[1], r.p_ref_m[2], r.psi_ref_rad, r.u[0], r.u[1], r.u[2], r.u[3], r.w_rad_s[0], r.w_rad_s[1],
                 r.w_rad_s[2], r.w_rad_s[3], r.region, r.mode);
}

ControlCsvFile::ControlCsvFile(const std::string& path) : path_(path), out_(path, std::ios::binary) {
  if (!out_) throw std::runtime_error(path + ": cannot open for writing");
  buffer_.reserve(kChunk + 4096);
  buffer_.append(kControlCsvHeader);
}

void ControlCsvFile::row(const ControlCsvRow& r) {
  append_control_csv_row(buffer_, r);
  if (buffer_.size() >= kChunk) flush();
}

void ControlCsvFile::flush() {
  out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  buffer_.clear();
}

void ControlCsvFile::close() {
  flush();
  out_.close();
  if (!out_) throw std::runtime_error(path_ + ": CSV write failed");
}

}  // namespace tgboa::flight
