#include "engine/render/video.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <stdexcept>
#include <system_error>

extern char** environ;  // NOLINT: POSIX, passed to posix_spawn

namespace fbsim::engine {
namespace {

std::string formatFps(double fps) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), fps);  // shortest exact form, e.g. "30", "29.97"
  return std::string(buf, result.ptr);
}

std::string quoted(const std::vector<std::string>& args) {
  std::string line = "ffmpeg";
  for (const auto& a : args) line += " '" + a + "'";
  return line;
}

std::string lastLines(const std::filesystem::path& path, std::size_t count) {
  std::ifstream in(path);
  std::deque<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    lines.push_back(line);
    if (lines.size() > count) lines.pop_front();
  }
  std::string text;
  for (const auto& l : lines) text += "\n  " + l;
  return text;
}

}  // namespace

std::optional<std::filesystem::path> findExecutable(const std::string& name) {
  const char* path_env = std::getenv("PATH");
  if (path_env == nullptr || name.empty()) return std::nullopt;
  const std::string path_list = path_env;
  std::size_t begin = 0;
  while (begin <= path_list.size()) {
    const std::size_t end = std::min(path_list.find(':', begin), path_list.size());
    const std::string dir = path_list.substr(begin, end - begin);
    const std::filesystem::path candidate = std::filesystem::path(dir.empty() ? "." : dir) / name;
    std::error_code ec;
    if (std::filesystem::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0) return candidate;
    begin = end + 1;
  }
  return std::nullopt;
}

std::vector<std::string> computeFfmpegArguments(const std::filesystem::path& frames_dir, double fps,
                                                const std::filesystem::path& video) {
  return {"-y", "-framerate", formatFps(fps), "-i", (frames_dir / "frame_%06d.png").string(),
          "-pix_fmt", "yuv420p", video.string()};
}

void assembleVideo(const std::filesystem::path& frames_dir, double fps, const std::filesystem::path& video) {
  if (!std::isfinite(fps) || fps <= 0.0) {
    throw std::invalid_argument("assembleVideo: fps must be finite and positive, got " + std::to_string(fps));
  }
  const std::vector<std::string> args = computeFfmpegArguments(frames_dir, fps, video);
  const std::optional<std::filesystem::path> ffmpeg = findExecutable("ffmpeg");
  if (!ffmpeg) {
    throw std::runtime_error("cannot assemble video '" + video.string() +
                             "': ffmpeg is not on PATH (install it, e.g. apt-get install ffmpeg); the frames are in '" +
                             frames_dir.string() + "', to encode them later run: " + quoted(args));
  }
  std::error_code ec;
  if (video.has_parent_path()) std::filesystem::create_directories(video.parent_path(), ec);

  const std::filesystem::path log = frames_dir / "ffmpeg.log";
  std::vector<std::string> argv_strings;
  argv_strings.push_back(ffmpeg->string());
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_strings) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);  // ffmpeg reads keys from stdin
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int spawn_error = posix_spawn(&pid, ffmpeg->c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawn_error != 0) {
    throw std::runtime_error("cannot start '" + ffmpeg->string() + "': " + std::strerror(spawn_error));
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error(std::string("waitpid for ffmpeg failed: ") + std::strerror(errno));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string how = WIFEXITED(status) ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                              : "was killed by signal " + std::to_string(WTERMSIG(status));
    throw std::runtime_error("ffmpeg " + how + " while encoding '" + video.string() + "' (command: " + quoted(args) +
                             "); last lines of " + log.string() + ":" + lastLines(log, 8));
  }
}

}  // namespace fbsim::engine
