#pragma once
// What a scenario needs for --frames/--fps/--size/--video: a renderer, a frame clock,
// a PNG frame sink and the optional video assembly, in one object.

#include "engine/render/camera.hpp"
#include "engine/render/frame_clock.hpp"
#include "engine/geometry.hpp"
#include "engine/render/png_writer.hpp"
#include "engine/render/renderer.hpp"

#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

namespace fbsim::engine {

struct ImageSize {
  int width = 640;   ///< [px]
  int height = 480;  ///< [px]
};

/// Options of a recording. Recording is on when frames_dir is set.
struct RenderOptions {
  std::filesystem::path frames_dir;  ///< --frames DIR: PNG frames go to DIR/frame_%06d.png; empty = off
  double fps = 30.0;                 ///< --fps: frames per second of simulated time
  std::optional<ImageSize> size;     ///< --size WxH: overrides camera.width/height when set
  std::filesystem::path video_path;  ///< --video FILE.mp4: assemble with ffmpeg at finish(); empty = none
  Camera camera;                     ///< from the scenario config (pose, fov, default size)
  RenderStyle style;                 ///< from the scenario config
  /// Frame the first captured scene automatically (camera target at the centre of its
  /// bounds, eye backed off along camera.p_WC - camera.p_WT until it all fits), for
  /// scenarios whose config gives no camera.
  bool auto_camera = false;

  [[nodiscard]] bool enabled() const { return !frames_dir.empty(); }
  /// The camera actually used: `camera` with `size` applied.
  [[nodiscard]] Camera effectiveCamera() const;
};

/// @throws std::invalid_argument naming the option: no frames_dir, fps not finite and
///         positive, bad camera or size, or a video with an odd width or height (yuv420p
///         needs even sizes).
void validateRenderOptions(const RenderOptions& options);

/// Records PNG frames of a simulation at options.fps of simulated time.
///
///   FrameRecorder recorder(options);                 // throws early on bad options / no ffmpeg
///   for (...) { step(); recorder.maybeCapture(t, world.placedVisuals()); }
///   recorder.finish();                                // assembles the video if asked
///
/// Frame k shows the first simulated time t >= k / fps that maybeCapture saw; when a step
/// spans several frame instants the image is repeated so that the frame count matches
/// simulated time. Frames left in DIR by an earlier run (frame_NNNNNN.png) are removed
/// when the recorder starts, so the video holds only this run.
class FrameRecorder {
 public:
  /// Creates the frame directory and the OSMesa renderer.
  /// @throws std::invalid_argument from validateRenderOptions.
  /// @throws std::runtime_error if a video is requested and ffmpeg is not on PATH (caught
  ///         before the run rather than after it), the directory cannot be created, or
  ///         OSMesa fails.
  explicit FrameRecorder(RenderOptions options, double t0 = 0.0);
  ~FrameRecorder();
  FrameRecorder(const FrameRecorder&) = delete;
  FrameRecorder& operator=(const FrameRecorder&) = delete;

  /// Renders and writes the frame(s) due at simulated time t; returns true if any was written.
  /// @throws as Renderer::render, writePng and FrameClock::framesDue.
  bool maybeCapture(double t, const std::vector<PlacedGeometry>& scene);

  /// Assembles the video if one was requested (once; later calls do nothing) and returns
  /// its path, or nullopt when no video was asked for. @throws as assembleVideo, and
  /// std::runtime_error if no frame was captured.
  std::optional<std::filesystem::path> finish();

  [[nodiscard]] int framesWritten() const { return frames_written_; }
  [[nodiscard]] const RenderStats& renderStats() const { return renderer_->stats(); }
  [[nodiscard]] const Camera& camera() const { return camera_; }
  void setCamera(const Camera& camera);  ///< @throws std::invalid_argument (validateCamera)
  [[nodiscard]] const RenderOptions& options() const { return options_; }
  [[nodiscard]] Renderer& renderer() { return *renderer_; }

 private:
  RenderOptions options_;
  Camera camera_;
  bool camera_framed_ = false;
  FrameClock clock_;
  PngFrameSink sink_;
  std::unique_ptr<Renderer> renderer_;
  int frames_written_ = 0;
  bool finished_ = false;
};

}  // namespace fbsim::engine
