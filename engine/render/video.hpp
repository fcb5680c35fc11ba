#pragma once
// Assembling PNG frames into an MP4 with the ffmpeg command-line tool, when installed.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fbsim::engine {

/// First executable file called `name` in the directories of $PATH, if any.
[[nodiscard]] std::optional<std::filesystem::path> findExecutable(const std::string& name);

/// The ffmpeg arguments (without the program name) for frames_dir/frame_%06d.png at
/// `fps` into `video`: -y -framerate FPS -i DIR/frame_%06d.png -pix_fmt yuv420p FILE.
[[nodiscard]] std::vector<std::string> computeFfmpegArguments(const std::filesystem::path& frames_dir, double fps,
                                                              const std::filesystem::path& video);

/// Runs ffmpeg (found on $PATH) to encode frames_dir/frame_%06d.png as `video`; its
/// output goes to frames_dir/ffmpeg.log. Creates the video's parent directory.
/// @throws std::runtime_error if ffmpeg is not on PATH (the message says so and gives
///         the command to run by hand), cannot be started, or exits with an error (the
///         message gives the exit status and the log's last lines).
/// @throws std::invalid_argument if fps is not finite and positive.
void assembleVideo(const std::filesystem::path& frames_dir, double fps, const std::filesystem::path& video);

}  // namespace fbsim::engine
