// FrameRecorder and the ffmpeg helper: frame files at the requested rate of simulated
// time, stale frames removed, and video assembly with a stand-in ffmpeg on PATH (the
// real one is not needed to check the command line and the error paths); and one real
// encode with the ffmpeg that scripts/setup.sh installs (scripts/packages.txt), read back
// with its ffprobe.

#include "engine/render/frame_recorder.hpp"
#include "engine/render/video.hpp"

#include <unistd.h>

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace fbsim::engine {
namespace {

using fbsim::testing::readFile;
using fbsim::testing::TempDir;

// Replaces PATH for the scope of a test.
struct ScopedPath {
  std::string saved;
  explicit ScopedPath(const std::string& value) {
    const char* old = std::getenv("PATH");
    saved = old != nullptr ? old : "";
    ::setenv("PATH", value.c_str(), 1);
  }
  ~ScopedPath() { ::setenv("PATH", saved.c_str(), 1); }
};

void writeScript(const std::filesystem::path& path, const std::string& body) {
  std::ofstream(path) << "#!/bin/sh\n" << body;
  std::filesystem::permissions(path, std::filesystem::perms::owner_all);
}

RenderOptions smallOptions(const std::filesystem::path& dir) {
  RenderOptions o;
  o.frames_dir = dir;
  o.fps = 10.0;
  o.size = ImageSize{64, 48};
  o.style.ground = false;
  return o;
}

int countFrames(const std::filesystem::path& dir) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".png") ++n;
  }
  return n;
}

TEST(FrameRecorder, WritesOneNumberedFramePerPeriodOfSimulatedTime) {
  const TempDir dir;
  std::ofstream(dir.path() / "frame_000050.png") << "stale frame of an earlier, longer run";
  FrameRecorder recorder(smallOptions(dir.path()));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "frame_000050.png"));

  Geometry box;
  box.shape = Box{{0.5, 0.5, 0.5}};
  PlacedGeometry placed{&box, Eigen::Isometry3d::Identity()};
  int captured = 0;
  for (int n = 0; n <= 100; ++n) captured += recorder.maybeCapture(0.01 * n, {placed}) ? 1 : 0;  // 0 .. 1 s
  // 10 fps over [0, 1] s: frames at 0, 0.1, ..., 1.0 (11, by hand), numbered 0..10.
  EXPECT_EQ(captured, 11);
  EXPECT_EQ(recorder.framesWritten(), 11);
  EXPECT_EQ(countFrames(dir.path()), 11);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "frame_000010.png"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "frame_000011.png"));
  EXPECT_EQ(recorder.renderStats().frames, 11);
  EXPECT_EQ(recorder.camera().width, 64);  // --size overrides the camera's 640x480
  EXPECT_FALSE(recorder.finish().has_value());  // no video asked for
}

TEST(FrameRecorder, RepeatsTheImageWhenAStepSpansSeveralFrames) {
  const TempDir dir;
  FrameRecorder recorder(smallOptions(dir.path()));
  EXPECT_TRUE(recorder.maybeCapture(0.0, {}));
  EXPECT_TRUE(recorder.maybeCapture(0.35, {}));  // frames 1, 2, 3 are due: one render, three files
  EXPECT_EQ(recorder.framesWritten(), 4);
  EXPECT_EQ(recorder.renderStats().frames, 2);
  EXPECT_EQ(readFile(dir.path() / "frame_000001.png"), readFile(dir.path() / "frame_000003.png"));
}

TEST(FrameRecorder, AutoCameraFramesTheFirstScene) {
  const TempDir dir;
  RenderOptions o = smallOptions(dir.path());
  o.auto_camera = true;
  FrameRecorder recorder(o);
  Geometry box;
  box.shape = Box{{2.0, 2.0, 2.0}};
  Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
  X_WG.translation() = Eigen::Vector3d(10.0, 0.0, 1.0);
  (void)recorder.maybeCapture(0.0, {PlacedGeometry{&box, X_WG}});
  EXPECT_NEAR((recorder.camera().p_WT - X_WG.translation()).norm(), 0.0, 1e-12);
}

TEST(FrameRecorder, RejectsBadOptions) {
  const TempDir dir;
  RenderOptions o = smallOptions(dir.path());
  o.frames_dir.clear();
  EXPECT_THROW(FrameRecorder{o}, std::invalid_argument);
  o = smallOptions(dir.path());
  o.fps = 0.0;
  EXPECT_THROW(FrameRecorder{o}, std::invalid_argument);
  o = smallOptions(dir.path());
  o.size = ImageSize{65, 48};
  o.video_path = dir.path() / "v.mp4";  // yuv420p needs even sizes
  EXPECT_THROW(validateRenderOptions(o), std::invalid_argument);
}

TEST(Video, MissingFfmpegIsAClearErrorBeforeTheRun) {
  const TempDir dir;
  ScopedPath path(dir.path().string());  // a PATH without ffmpeg
  RenderOptions o = smallOptions(dir.path() / "frames");
  o.video_path = dir.path() / "out.mp4";
  try {
    FrameRecorder recorder(o);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ffmpeg"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not on PATH"), std::string::npos) << e.what();
  }
  try {
    assembleVideo(dir.path(), 30.0, dir.path() / "out.mp4");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ffmpeg is not on PATH"), std::string::npos) << e.what();
  }
}

TEST(Video, RunsFfmpegWithTheDocumentedCommandLine) {
  const TempDir dir;
  const std::filesystem::path bin = dir.path() / "bin";
  std::filesystem::create_directories(bin);
  // Stand-in: records its arguments one per line, then creates the output (last argument).
  writeScript(bin / "ffmpeg", "for a in \"$@\"; do echo \"$a\"; done > \"" + (dir.path() / "args.txt").string() +
                                  "\"\nfor a in \"$@\"; do last=\"$a\"; done\necho video > \"$last\"\n");
  ScopedPath path(bin.string() + ":/usr/bin:/bin");
  RenderOptions o = smallOptions(dir.path() / "frames");
  o.fps = 25.0;
  o.video_path = dir.path() / "videos" / "run.mp4";
  FrameRecorder recorder(o);
  (void)recorder.maybeCapture(0.0, {});
  (void)recorder.maybeCapture(0.04, {});
  const auto video = recorder.finish();
  ASSERT_TRUE(video.has_value());
  EXPECT_TRUE(std::filesystem::exists(*video));
  const std::string expected = "-y\n-framerate\n25\n-i\n" + (dir.path() / "frames" / "frame_%06d.png").string() +
                               "\n-pix_fmt\nyuv420p\n" + (dir.path() / "videos" / "run.mp4").string() + "\n";
  EXPECT_EQ(readFile(dir.path() / "args.txt"), expected);
  EXPECT_FALSE(recorder.finish().has_value());  // once only
}

TEST(Video, FailingFfmpegReportsStatusAndLog) {
  const TempDir dir;
  writeScript(dir.path() / "ffmpeg", "echo 'frame_%06d.png: No such file or directory' >&2\nexit 3\n");
  ScopedPath path(dir.path().string() + ":/usr/bin:/bin");
  try {
    assembleVideo(dir.path(), 29.97, dir.path() / "out.mp4");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("status 3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("No such file or directory"), std::string::npos) << msg;
    EXPECT_NE(msg.find("29.97"), std::string::npos) << msg;
  }
}


// Runs `command` through the shell; returns its exit status and standard output.
std::pair<int, std::string> runCommand(const std::string& command) {
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return {-1, ""};
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
  return {::pclose(pipe), out};
}

// "key=value" lines (ffprobe -of default=noprint_wrappers=1) as a map.
std::map<std::string, std::string> keyValues(const std::string& text) {
  std::map<std::string, std::string> m;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) m[line.substr(0, eq)] = line.substr(eq + 1);
  }
  return m;
}

// --video after the README's set-up: the real ffmpeg encodes the recorder's frames, and a
// decoder (ffprobe, installed with ffmpeg) reads back as many frames of the size asked for.
// Fails (rather than skips) without ffmpeg: scripts/setup.sh must have installed it.
TEST(Video, RealFfmpegEncodesFramesThatDecodeBack) {
  const auto ffmpeg = findExecutable("ffmpeg");
  const auto ffprobe = findExecutable("ffprobe");
  ASSERT_TRUE(ffmpeg.has_value() && ffprobe.has_value())
      << "ffmpeg / ffprobe not on PATH: scripts/setup.sh installs them (scripts/packages.txt lists ffmpeg)";
  const TempDir dir;
  RenderOptions o = smallOptions(dir.path() / "frames");
  o.fps = 10.0;
  o.size = ImageSize{64, 48};
  o.video_path = dir.path() / "videos" / "run.mp4";
  FrameRecorder recorder(o);
  Geometry box;
  box.shape = Box{{0.5, 0.5, 0.5}};
  for (int n = 0; n < 7; ++n) {  // t = 0, 0.1, ..., 0.6 s at 10 fps: 7 frames, the box moving
    Eigen::Isometry3d X_WG = Eigen::Isometry3d::Identity();
    X_WG.translation() = Eigen::Vector3d(0.2 * n, 0.0, 0.0);
    ASSERT_TRUE(recorder.maybeCapture(0.1 * n, {PlacedGeometry{&box, X_WG}}));
  }
  ASSERT_EQ(recorder.framesWritten(), 7);
  const auto video = recorder.finish();
  ASSERT_TRUE(video.has_value());
  ASSERT_TRUE(std::filesystem::exists(*video));
  EXPECT_GT(std::filesystem::file_size(*video), 0u);
  // -count_frames decodes the whole stream: nb_read_frames is what a player would show.
  const auto [status, out] =
      runCommand("'" + ffprobe->string() +
                 "' -v error -select_streams v:0 -count_frames -show_entries "
                 "stream=codec_type,width,height,pix_fmt,r_frame_rate,nb_read_frames -of default=noprint_wrappers=1 '" +
                 video->string() + "'");
  ASSERT_EQ(status, 0) << out;
  const auto info = keyValues(out);
  EXPECT_EQ(info.count("codec_type") ? info.at("codec_type") : "", "video") << out;
  EXPECT_EQ(info.count("width") ? info.at("width") : "", "64") << out;
  EXPECT_EQ(info.count("height") ? info.at("height") : "", "48") << out;
  EXPECT_EQ(info.count("pix_fmt") ? info.at("pix_fmt") : "", "yuv420p") << out;
  EXPECT_EQ(info.count("r_frame_rate") ? info.at("r_frame_rate") : "", "10/1") << out;
  EXPECT_EQ(info.count("nb_read_frames") ? info.at("nb_read_frames") : "", "7") << out;
}

}  // namespace
}  // namespace fbsim::engine
