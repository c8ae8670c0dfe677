#pragma once
// Writing a command's JSON document to a file: one place for the indentation
// and for the error a full disk or a bad path gives. Private to src/app.

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace tgboa::app {

// Throws std::runtime_error naming the path when it cannot be written whole.
inline void write_json_file(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error(path + ": cannot write");
}

}  // namespace tgboa::app
