// The controller CSV schema: header, one row's exact text, the file writer.

#include "tgboa/flight/control_csv.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/run_process.hpp"

namespace tgboa::flight {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

ControlCsvRow sample_row() {
  ControlCsvRow r;
  r.t_s = 1.25;
  r.p_m = {1.0, -2.5, 1.5};
  r.euler_rad = {0.01, -0.02, 0.0};
  r.p_ref_m = {1.1, -2.4, 1.5};
  r.psi_ref_rad = 0.0;
  r.u = {12.75, 0.125, -0.5, 0.0};
  r.w_rad_s = {311.504, 252.7, 157.05, 240.49};
  r.region = 5;
  r.mode = "flying";
  return r;
}

TEST(ControlCsv, HeaderNamesTwentyOneColumns) {
  const std::string header(kControlCsvHeader);
  ASSERT_EQ(header.back(), '\n');
  const auto columns = split(header.substr(0, header.size() - 1));
  ASSERT_EQ(columns.size(), 21u);
  EXPECT_EQ(columns.front(), "t");
  EXPECT_EQ(columns[15], "w1");
  EXPECT_EQ(columns.back(), "mode");
}

// The exact text of the pipeline's control.csv rows (compared byte for byte
// across runs): 3 decimals of time, 6 of states and inputs, 2 of rotor speeds.
TEST(ControlCsv, RowFormatIsFixed) {
  std::string out;
  append_control_csv_row(out, sample_row());
  EXPECT_EQ(out,
            "1.250,1.000000,-2.500000,1.500000,0.010000,-0.020000,0.000000,1.100000,-2.400000,1.500000,0.000000,"
            "12.750000,0.125000,-0.500000,0.000000,311.50,252.70,157.05,240.49,5,flying\n");
  EXPECT_EQ(split(out.substr(0, out.size() - 1)).size(), 21u);
  append_control_csv_row(out, sample_row());
  EXPECT_EQ(out.size(), 2 * out.find('\n') + 2);  // appends
}

TEST(ControlCsv, FileWritesHeaderAndRows) {
  const std::string dir = tgboa::testing::make_temp_dir("control_csv");
  const std::string path = dir + "/c.csv";
  {
    ControlCsvFile f(path);
    for (int i = 0; i < 3; ++i) f.row(sample_row());
    f.close();
  }
  std::ifstream in(path);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line + "\n", std::string(kControlCsvHeader));
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 3);
  std::filesystem::remove_all(dir);
}

TEST(ControlCsv, UnwritablePathThrowsNamingIt) {
  try {
    ControlCsvFile f("/nonexistent-dir/c.csv");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/c.csv"), std::string::npos);
  }
}

}  // namespace
}  // namespace tgboa::flight
