#pragma once
// Which SIMD code the vision kernels run. tgboa_vision is compiled for every
// Highway target of the architecture (x86: SSSE3, SSE4, AVX2, AVX-512 and a
// scalar fallback; Arm: NEON, SVE, SVE2) and picks the best one this CPU supports
// on first use. The functions here name them and, for tests and benchmarks,
// pin one, so each target can be checked against the others.
//
// Thread safety: the queries may be called from any thread. pin_simd_target()
// changes what every thread's next vision call runs: call it only while no
// other thread is in Binarizer or ComponentLabeller (tests, benchmarks).

#include <cstdint>
#include <vector>

namespace tgboa::vision {

struct SimdTarget {
  std::int64_t bit = 0;       // Highway's HWY_* target bit
  const char* name = "";      // Highway's name for it, e.g. "AVX2"
};

// The targets compiled in that this CPU can run, best first (allocates).
[[nodiscard]] std::vector<SimdTarget> supported_simd_targets();

// The target the next vision call will run.
[[nodiscard]] SimdTarget active_simd_target() noexcept;

// Runs only `target` (one of supported_simd_targets()) from the next call
// on; 0 returns to the best target the CPU supports.
void pin_simd_target(std::int64_t target) noexcept;

}  // namespace tgboa::vision
