#include "engine/render/frame_recorder.hpp"

#include "engine/render/video.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fbsim::engine {

Camera RenderOptions::effectiveCamera() const {
  Camera c = camera;
  if (size) {
    c.width = size->width;
    c.height = size->height;
  }
  return c;
}

void validateRenderOptions(const RenderOptions& options) {
  if (!options.enabled()) throw std::invalid_argument("render options: no frames directory (--frames) given");
  if (!std::isfinite(options.fps) || options.fps <= 0.0) {
    throw std::invalid_argument("render options: fps must be finite and positive, got " + std::to_string(options.fps));
  }
  const Camera camera = options.effectiveCamera();
  validateCamera(camera);
  validateRenderStyle(options.style);
  if (!options.video_path.empty() && (camera.width % 2 != 0 || camera.height % 2 != 0)) {
    throw std::invalid_argument("render options: --video needs an even width and height (yuv420p), got " +
                                std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
}

namespace {
const RenderOptions& checked(const RenderOptions& options) {
  validateRenderOptions(options);
  if (!options.video_path.empty() && !findExecutable("ffmpeg")) {
    throw std::runtime_error("render options: --video " + options.video_path.string() +
                             " needs ffmpeg, which is not on PATH (install it, e.g. apt-get install ffmpeg, "
                             "or drop --video and keep the PNG frames)");
  }
  return options;
}
}  // namespace

FrameRecorder::FrameRecorder(RenderOptions options, double t0)
    : options_(checked(options)),
      camera_(options_.effectiveCamera()),
      clock_(options_.fps, t0),
      sink_(options_.frames_dir),
      renderer_(std::make_unique<Renderer>(options_.style)) {
  sink_.removeStaleFrames();
}

FrameRecorder::~FrameRecorder() = default;

void FrameRecorder::setCamera(const Camera& camera) {
  validateCamera(camera);
  camera_ = camera;
  camera_framed_ = true;  // an explicit camera wins over auto framing
}

bool FrameRecorder::maybeCapture(double t, const std::vector<PlacedGeometry>& scene) {
  const int due = clock_.framesDue(t);
  if (due == 0) return false;
  if (options_.auto_camera && !camera_framed_ && !scene.empty()) {
    const Eigen::AlignedBox3d bounds_W = computeSceneBounds(scene, renderer_->meshCache());
    camera_ = computeCameraFraming(bounds_W, camera_.p_WC - camera_.p_WT, camera_);
    camera_framed_ = true;
  }
  const Image image = renderer_->render(scene, camera_);
  const std::int64_t last = clock_.nextIndex() - 1;  // the due frames are last-due+1 .. last
  if (last > 999999) {
    throw std::runtime_error("FrameRecorder: frame " + std::to_string(last) + " at t = " + std::to_string(t) +
                             " s exceeds the frame_%06d.png numbering; lower --fps");
  }
  std::filesystem::path first_path;
  for (std::int64_t k = last - due + 1; k <= last; ++k) {
    if (first_path.empty()) {
      first_path = sink_.write(static_cast<int>(k), image);
    } else {
      // A repeated frame: the same bytes, so copy the file rather than encode again.
      std::filesystem::copy_file(first_path, PngFrameSink::framePath(sink_.dir(), static_cast<int>(k)),
                                 std::filesystem::copy_options::overwrite_existing);
    }
    ++frames_written_;
  }
  return true;
}

std::optional<std::filesystem::path> FrameRecorder::finish() {
  if (options_.video_path.empty() || finished_) return std::nullopt;
  finished_ = true;
  if (frames_written_ == 0) {
    throw std::runtime_error("FrameRecorder: no frame was captured, cannot assemble '" + options_.video_path.string() +
                             "'");
  }
  assembleVideo(sink_.dir(), options_.fps, options_.video_path);
  return options_.video_path;
}

}  // namespace fbsim::engine
