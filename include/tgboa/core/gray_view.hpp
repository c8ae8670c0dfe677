#pragma once
// A non-owning view of an 8-bit single-channel image. The live path builds one
// over the decoder's Y plane, so nothing is copied between GStreamer and Otsu.
// Thread safety: a plain value; whoever owns the pixels decides who may read.

#include <cstddef>
#include <cstdint>

namespace tgboa::core {

struct GrayView {
  const std::uint8_t* data = nullptr;
  int width_px = 0;
  int height_px = 0;
  std::ptrdiff_t stride_bytes = 0;  // bytes from one row to the next, >= width_px

  [[nodiscard]] const std::uint8_t* row(int y) const noexcept { return data + static_cast<std::ptrdiff_t>(y) * stride_bytes; }
  [[nodiscard]] bool empty() const noexcept { return data == nullptr || width_px <= 0 || height_px <= 0; }
  [[nodiscard]] std::size_t pixel_count() const noexcept {
    return static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px);
  }
};

}  // namespace tgboa::core
