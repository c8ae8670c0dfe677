#pragma once
// The cost of one 1 kHz control step (reference + controller + RK4 model),
// flying the paper's f7 vector: the work the control thread does per period.
// Threading: the caller's thread.

#include <cstdint>

namespace tgboa::bench {

// Mean microseconds per step over `steps` steps after 1000 warm-up steps.
// Throws std::runtime_error if the flight diverges.
[[nodiscard]] double control_step_us(std::uint64_t steps);

}  // namespace tgboa::bench
