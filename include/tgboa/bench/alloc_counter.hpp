#pragma once
// Process-wide count of heap allocations, for benchmarks and the zero-
// allocation tests: linking alloc_counter.cpp replaces the global operator
// new/delete with counting versions (malloc underneath). Any thread may call.

#include <cstdint>

namespace tgboa::bench {

// Number of operator new calls (all forms) since the process started.
[[nodiscard]] std::uint64_t allocation_count() noexcept;

// Counts allocations made between construction and per_iteration().
class AllocCounter {
 public:
  AllocCounter() noexcept : start_(allocation_count()) {}
  [[nodiscard]] std::uint64_t count() const noexcept { return allocation_count() - start_; }
  [[nodiscard]] double per_iteration(std::uint64_t iterations) const noexcept {
    return iterations == 0 ? 0.0 : static_cast<double>(count()) / static_cast<double>(iterations);
  }

 private:
  std::uint64_t start_;
};

}  // namespace tgboa::bench
