#pragma once
// An 8-bit RGB image in memory: what the renderer produces and the PNG writer stores.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace fbsim::engine {

/// Row-major RGB image, 3 bytes per pixel, row 0 at the top (as in PNG files).
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< size 3 * width * height

  Image() = default;
  /// @throws std::invalid_argument if width or height is not positive.
  Image(int w, int h) : width(w), height(h) {
    if (w <= 0 || h <= 0) {
      throw std::invalid_argument("Image: size must be positive, got " + std::to_string(w) + "x" +
                                  std::to_string(h));
    }
    rgb.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3U, 0);
  }

  /// Index of pixel (x, y)'s red byte; x to the right, y down from the top row.
  [[nodiscard]] std::size_t index(int x, int y) const {
    return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3U;
  }
  [[nodiscard]] const std::uint8_t* pixel(int x, int y) const { return rgb.data() + index(x, y); }
  [[nodiscard]] std::uint8_t* pixel(int x, int y) { return rgb.data() + index(x, y); }
  /// True if the buffer matches the size (what every consumer checks first).
  [[nodiscard]] bool valid() const {
    return width > 0 && height > 0 &&
           rgb.size() == static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3U;
  }
};

}  // namespace fbsim::engine
