#pragma once
// The client side of the allocation probe: `tgboa bench` gets its heap
// allocations per frame from tgboa_bench_allocs (src/bench/alloc_probe_main.cpp),
// a process of its own because it carries the counting allocator
// (alloc_counter.hpp) that the tgboa executable must not.
//
// Threading: the caller's thread; it waits for the probe to exit.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace tgboa::bench {

struct AllocProbeRequest {
  std::string executable;  // the probe; empty or missing: not built
  std::string video;       // the recording
  std::uint64_t warmup_frames = 100;
  std::string config;      // YAML profile passed on (empty: built-in)
};

// Runs the probe and returns its JSON object ({"pipeline": ..., "stock": ...});
// null, with `note` saying why, when it is not built, cannot start, fails or
// prints no JSON.
[[nodiscard]] nlohmann::json measure_allocations(const AllocProbeRequest& request, std::string& note);

}  // namespace tgboa::bench
