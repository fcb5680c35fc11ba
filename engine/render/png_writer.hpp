#pragma once
// PNG output through libpng: single images and numbered frame sequences.

#include "engine/render/image.hpp"

#include <filesystem>
#include <string>

namespace fbsim::engine {

/// Writes an 8-bit RGB PNG file (overwrites an existing file).
/// @throws std::invalid_argument if the image is not valid (size and buffer disagree).
/// @throws std::runtime_error if the file cannot be opened or libpng fails; the message
///         names the file.
void writePng(const std::filesystem::path& path, const Image& image);

/// Writes numbered frames DIR/frame_000000.png, DIR/frame_000001.png, ... The numbering
/// is the caller's (FrameRecorder uses frame k = simulated time k / fps), so a video
/// assembled with ffmpeg's `frame_%06d.png` pattern plays at the right speed.
class PngFrameSink {
 public:
  /// Creates the directory (and parents) if needed.
  /// @throws std::runtime_error if it cannot be created or exists as a non-directory.
  explicit PngFrameSink(std::filesystem::path dir);

  /// Path of frame `index` in `dir`: dir/frame_%06d.png.
  /// @throws std::invalid_argument if index is negative or above 999999.
  [[nodiscard]] static std::filesystem::path framePath(const std::filesystem::path& dir, int index);

  /// Writes frame `index` and returns its path. @throws as writePng and framePath.
  std::filesystem::path write(int index, const Image& image);

  /// Removes frame_NNNNNN.png files (exactly that pattern) left in the directory by an
  /// earlier run, so that a video assembled from the pattern holds only this run's
  /// frames. Returns how many were removed.
  int removeStaleFrames();

  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }
  [[nodiscard]] static constexpr const char* pattern() { return "frame_%06d.png"; }

 private:
  std::filesystem::path dir_;
};

}  // namespace fbsim::engine
