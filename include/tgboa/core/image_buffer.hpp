#pragma once
// An owning, contiguous 8-bit image whose storage is reserved once and reused:
// reshape() only allocates when a frame is larger than anything seen before, so
// a stage that reshapes every frame does no heap allocation in steady state.
// Thread safety: not shared; one stage owns a buffer at a time.

#include <cstdint>
#include <vector>

#include "tgboa/core/gray_view.hpp"

namespace tgboa::core {

class ImageBuffer {
 public:
  ImageBuffer() = default;
  ImageBuffer(int width_px, int height_px) { reshape(width_px, height_px); }

  // Reserves storage for frames up to width_px x height_px (may allocate).
  void reserve(int width_px, int height_px) {
    pixels_.reserve(static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px));
  }
  // Sets the size; allocates only if the capacity is too small.
  void reshape(int width_px, int height_px) {
    width_px_ = width_px;
    height_px_ = height_px;
    pixels_.resize(static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px));
  }
  [[nodiscard]] bool fits(int width_px, int height_px) const noexcept {
    return static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px) <= pixels_.capacity();
  }

  [[nodiscard]] int width_px() const noexcept { return width_px_; }
  [[nodiscard]] int height_px() const noexcept { return height_px_; }
  [[nodiscard]] std::uint8_t* data() noexcept { return pixels_.data(); }
  [[nodiscard]] const std::uint8_t* data() const noexcept { return pixels_.data(); }
  [[nodiscard]] std::uint8_t* row(int y) noexcept { return pixels_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(width_px_); }
  [[nodiscard]] const std::uint8_t* row(int y) const noexcept {
    return pixels_.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(width_px_);
  }
  [[nodiscard]] GrayView view() const noexcept { return GrayView{pixels_.data(), width_px_, height_px_, width_px_}; }

 private:
  std::vector<std::uint8_t> pixels_;
  int width_px_ = 0;
  int height_px_ = 0;
};

}  // namespace tgboa::core
