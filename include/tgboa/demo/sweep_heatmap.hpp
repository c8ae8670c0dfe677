#pragma once
// The heat maps of a sweep (`tgboa demo --sweep ... --out DIR`,
// `tgboa demo-merge`): per profile, the success rate of every cell on a
// colour map (viridis, 0 % dark to 100 % bright) with its value and count
// written in, the keys and values on the axes and a colour bar. One key: one
// row of cells; two keys: a grid (first key across, second down); three
// keys: one such grid per value of the third. Drawn with OpenCV alone (no
// Python). Main thread; allocates freely.

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace tgboa::demo {

// The heat map of results[profile] of a sweep.json document (sweep_json()).
[[nodiscard]] cv::Mat sweep_heatmap(const nlohmann::json& sweep, std::size_t profile);

// Writes DIR/heatmap-<profile>.png for every profile; returns their paths.
// Throws std::runtime_error naming a file that cannot be written.
std::vector<std::string> write_sweep_heatmaps(const nlohmann::json& sweep, const std::string& dir);

}  // namespace tgboa::demo
