#include "scenarios/common/output.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include <fcntl.h>
#include <stdio.h>  // renameat2, RENAME_EXCHANGE (glibc >= 2.28)
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace fbsim::scenario {
namespace {

namespace fs = std::filesystem;

constexpr const char* kMarkerTmp = ".fbsim-output.json.tmp";
constexpr std::uintmax_t kMaxMarkerBytes = 64u << 20;

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }
std::string errnoText(int e) { return std::generic_category().message(e); }

// ---- the destination, split -----------------------------------------------------------

struct Destination {
  fs::path shown;   // as given, without trailing separators
  fs::path parent;  // "." for a bare name
  std::string name;
};

Destination splitDestination(fs::path given, const char* option) {
  if (given.empty())
    throw OutputRefused(std::string(option) +
                        " '': an empty path names no folder; give the folder for the outputs, e.g. --out out/results");
  while (!given.has_filename() && given.has_relative_path()) given = given.parent_path();  // "out/" is "out"
  const std::string shown = given.string();
  if (!given.has_relative_path())
    throw OutputRefused(std::string(option) + " " + shown +
                        ": that is the root folder; fbsim replaces its output folder as a whole and would have to "
                        "empty it. Name a folder of its own, e.g. --out /tmp/results");
  const fs::path name = given.filename();
  if (name == "." || name == "..")
    throw OutputRefused(std::string(option) + " " + shown + ": names " +
                        (name == "." ? "the current folder ('.')" : "a parent folder ('..')") +
                        ", which fbsim would have to empty: outputs go into a folder of their own, replaced as a "
                        "whole. Name one, e.g. --out " +
                        (given.parent_path().empty() ? fs::path("results") : given.parent_path() / "results").string());
  Destination d;
  d.shown = given;
  d.parent = given.parent_path().empty() ? fs::path(".") : given.parent_path();
  d.name = name.string();
  return d;
}

// ---- markers --------------------------------------------------------------------------

std::string jsonString(const Json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

long long jsonInteger(const Json& j, const char* key, long long fallback) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number_integer() ? it->get<long long>() : fallback;
}

/// The marker of `dir` if it is a regular file (not a link) holding a JSON object.
std::optional<Json> readMarker(const fs::path& dir) {
  std::error_code ec;
  const fs::path file = dir / kOutputMarker;
  if (fs::symlink_status(file, ec).type() != fs::file_type::regular || ec) return std::nullopt;
  const auto size = fs::file_size(file, ec);
  if (ec || size > kMaxMarkerBytes) return std::nullopt;
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) return std::nullopt;
  Json j = Json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  return j;
}

/// Writes the marker through a temporary file and a rename: never half-written.
void writeMarker(const fs::path& dir, const Json& marker) {
  const fs::path tmp = dir / kMarkerTmp;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << marker.dump(2) << '\n';
    out.close();
    if (!out) throw std::runtime_error(tmp.string() + ": cannot write the output marker");
  }
  std::error_code ec;
  fs::rename(tmp, dir / kOutputMarker, ec);
  if (ec) throw std::runtime_error((dir / kOutputMarker).string() + ": cannot write the output marker: " + ec.message());
}

const char* describeType(fs::file_type t) {
  switch (t) {
    case fs::file_type::regular: return "a file";
    case fs::file_type::directory: return "a folder";
    case fs::file_type::symlink: return "a symbolic link";
    case fs::file_type::block: return "a block device";
    case fs::file_type::character: return "a character device";
    case fs::file_type::fifo: return "a named pipe";
    case fs::file_type::socket: return "a socket";
    default: return "something that is not a folder";
  }
}

/// The folders and files below `dir` (not the marker), relative, '/'-separated, sorted.
Json listContents(const fs::path& dir, const std::string& scenario, const std::string& state) {
  std::set<std::string> folders, files;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot list the outputs: " + ec.message());
  for (const fs::recursive_directory_iterator end; it != end;) {
    const std::string rel = it->path().lexically_relative(dir).generic_string();
    const auto type = it->symlink_status(ec).type();
    if (!(it.depth() == 0 && (rel == kOutputMarker || rel == kMarkerTmp))) {
      if (type == fs::file_type::directory) folders.insert(rel);
      if (type == fs::file_type::regular) files.insert(rel);
    }
    it.increment(ec);
    if (ec) throw std::runtime_error(dir.string() + ": cannot list the outputs: " + ec.message());
  }
  Json m;
  m["fbsim_output"] = kOutputFormatVersion;
  m["written_by"] = "fbsim";
  m["state"] = state;
  m["scenario"] = scenario;
  m["note"] =
      "A later fbsim run with the same --out replaces this folder as a whole, as long as it holds nothing but the "
      "folders and files listed here; anything else in it makes that run refuse (docs/reliability.md).";
  m["folders"] = Json(std::vector<std::string>(folders.begin(), folders.end()));
  m["files"] = Json(std::vector<std::string>(files.begin(), files.end()));
  return m;
}

/// What below `dir` its marker does not list (or lists as another type), described, up
/// to three named; "" when nothing.
std::string unlistedEntries(const fs::path& dir, const Json& marker) {
  std::set<std::string> folders, files;
  using Listed = std::pair<const char*, std::set<std::string>*>;
  for (const auto& [key, set] : {Listed{"folders", &folders}, Listed{"files", &files}}) {
    const auto it = marker.find(key);
    if (it == marker.end() || !it->is_array()) continue;
    for (const auto& e : *it)
      if (e.is_string()) set->insert(e.get<std::string>());
  }
  std::vector<std::string> named;
  std::size_t count = 0;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, ec);
  if (ec) return "an unreadable folder (" + ec.message() + ")";
  for (const fs::recursive_directory_iterator end; it != end;) {
    const std::string rel = it->path().lexically_relative(dir).generic_string();
    const auto type = it->symlink_status(ec).type();
    const bool skip = it.depth() == 0 && (rel == kOutputMarker || rel == kMarkerTmp);
    const bool listed = (type == fs::file_type::directory && folders.count(rel) > 0) ||
                        (type == fs::file_type::regular && files.count(rel) > 0);
    if (!skip && !listed) {
      ++count;
      if (named.size() < 3)
        named.push_back("'" + rel + "'" + (type == fs::file_type::regular ? "" : std::string(" (") + describeType(type) + ")"));
      if (type == fs::file_type::directory) it.disable_recursion_pending();
    }
    it.increment(ec);
    if (ec) return "an unreadable entry (" + ec.message() + ")";
  }
  if (count == 0) return "";
  std::string text;
  for (std::size_t i = 0; i < named.size(); ++i) text += (i ? ", " : "") + named[i];
  if (count > named.size()) text += " and " + std::to_string(count - named.size()) + " more";
  return text;
}

// ---- what is at the destination -------------------------------------------------------

enum class Found { kAbsent, kEmpty, kOwn };

struct Inspection {
  Found found = Found::kAbsent;
  std::string refusal;  // empty: may be used
};

/// `state`: the marker state that makes a folder fbsim's own here ("complete" for --out,
/// "failed" for <out>.failed). Reads only.
Inspection inspect(const fs::path& path, const fs::path& parent, const std::string& option, const std::string& state) {
  const std::string head = option + " " + path.string() + ": ";
  Inspection r;
  std::error_code ec;
  const auto st = fs::symlink_status(path, ec);
  if (st.type() == fs::file_type::not_found) return r;
  if (ec) {
    r.refusal = head + "cannot be examined (" + ec.message() + ")";
    return r;
  }
  if (st.type() == fs::file_type::symlink) {
    const fs::path target = fs::read_symlink(path, ec);
    r.refusal = head + "that is a symbolic link" + (ec ? std::string() : " (to " + q(target) + ")") +
                "; fbsim neither writes through links nor replaces them. Give the folder itself" +
                (ec ? std::string() : " (e.g. " + option + " " + target.string() + ")") + ", or remove the link.";
    return r;
  }
  if (st.type() != fs::file_type::directory) {
    r.refusal = head + "that is " + describeType(st.type()) +
                ", not an output folder; fbsim only replaces folders it wrote itself, nothing else. Choose another " +
                option + ", or move it away.";
    return r;
  }
  struct stat sd {}, sp {};
  if (::stat(path.c_str(), &sd) == 0 && ::stat(parent.c_str(), &sp) == 0 && sd.st_dev != sp.st_dev) {
    r.refusal = head + "that is a mount point; fbsim replaces its output folder by renaming, which cannot replace a "
                       "mount point. Use a folder inside it, e.g. " + option + " " + (path / "results").string();
    return r;
  }
  {
    std::error_code e1, e2;
    const fs::path canon = fs::canonical(path, e1), cwd = fs::current_path(e2);
    if (!e1 && !e2 && std::mismatch(canon.begin(), canon.end(), cwd.begin(), cwd.end()).first == canon.end()) {
      r.refusal = head + "that is the current folder or holds it; fbsim replaces its output folder as a whole. "
                         "Name a folder of its own, e.g. " + option + " " + (path / "results").string();
      return r;
    }
  }
  const bool empty = fs::is_empty(path, ec);
  if (ec) {
    r.refusal = head + "the folder cannot be read (" + ec.message() + ")";
    return r;
  }
  if (empty) {
    r.found = Found::kEmpty;
    return r;
  }
  const auto marker = readMarker(path);
  const long long version = marker ? jsonInteger(*marker, "fbsim_output", -1) : -1;
  if (!marker || version < 1) {
    std::vector<std::string> names;
    std::size_t count = 0;
    for (fs::directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec))
      if (++count <= 3) names.push_back(q(it->path().filename()));
    std::string some;
    for (std::size_t i = 0; i < names.size(); ++i) some += (i ? ", " : "") + names[i];
    r.refusal = head + "that is a folder fbsim did not write (it has no " + kOutputMarker + "), holding " +
                std::to_string(count) + (count == 1 ? " entry: " : " entries, e.g. ") + some +
                ". fbsim only replaces folders it wrote itself and never deletes other files: choose a new or "
                "empty folder, e.g. " + option + " " + (path / "results").string();
    return r;
  }
  if (version > kOutputFormatVersion) {
    r.refusal = head + "written by a newer fbsim (output format " + std::to_string(version) + ", this one knows " +
                std::to_string(kOutputFormatVersion) + "); not replaced. Choose another " + option +
                " or remove the folder yourself.";
    return r;
  }
  const std::string found_state = jsonString(*marker, "state");
  if (found_state != state) {
    r.refusal = head + "that is an fbsim folder in state '" + found_state + "', not " +
                (state == "complete" ? "a finished output folder" : "a failed run's folder") +
                "; not replaced. Move it away, or choose another " + option + ".";
    return r;
  }
  const std::string extra = unlistedEntries(path, *marker);
  if (!extra.empty()) {
    r.refusal = head + "written by fbsim, but it now also holds what fbsim did not write: " + extra +
                "; replacing the folder would delete them. Move them elsewhere, or choose another " + option + ".";
    return r;
  }
  r.found = Found::kOwn;
  return r;
}

// ---- staging names --------------------------------------------------------------------

std::string stagingPrefix(const std::string& name) { return "." + name + ".fbsim-staging-"; }

std::string randomToken() {
  std::random_device rd;
  const std::uint64_t v = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016" PRIx64, v);
  return buf;
}

/// "<pid>-<16 hex digits>" -> pid, token.
bool parseStagingSuffix(const std::string& s, long long& pid, std::string& token) {
  const auto dash = s.find('-');
  if (dash == std::string::npos || dash == 0 || s.size() - dash - 1 != 16) return false;
  for (std::size_t i = 0; i < dash; ++i)
    if (s[i] < '0' || s[i] > '9') return false;
  token = s.substr(dash + 1);
  if (token.find_first_not_of("0123456789abcdef") != std::string::npos) return false;
  const auto res = std::from_chars(s.data(), s.data() + dash, pid);
  return res.ec == std::errc();
}

/// Creates "<parent>/.<name>.fbsim-staging-<pid>-<token>" (a fresh name). Returns it and the token.
fs::path makeUniqueFolder(const fs::path& parent, const std::string& name, std::string& token, bool create) {
  for (int attempt = 0; attempt < 16; ++attempt) {
    token = randomToken();
    const fs::path p = parent / (stagingPrefix(name) + std::to_string(::getpid()) + "-" + token);
    if (!create) {
      std::error_code ec;
      if (fs::symlink_status(p, ec).type() == fs::file_type::not_found) return p;
      continue;
    }
    if (::mkdir(p.c_str(), 0777) == 0) return p;
    if (errno != EEXIST)
      throw std::runtime_error(p.string() + ": cannot create the staging folder: " + errnoText(errno));
  }
  throw std::runtime_error(parent.string() + ": cannot find a free staging folder name");
}

/// Removes the staging folders of earlier runs on this destination that did not finish
/// (killed): only folders whose name and marker agree. Called with the lock held, so no
/// live run owns them.
void removeStaleStaging(const fs::path& parent, const std::string& name) {
  const std::string prefix = stagingPrefix(name);
  std::vector<std::pair<fs::path, long long>> stale;
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string file = it->path().filename().string();
    if (file.compare(0, prefix.size(), prefix) != 0) continue;
    long long pid = 0;
    std::string token;
    if (!parseStagingSuffix(file.substr(prefix.size()), pid, token)) continue;
    std::error_code e;
    if (it->symlink_status(e).type() != fs::file_type::directory) continue;
    const auto marker = readMarker(it->path());
    if (!marker || jsonInteger(*marker, "fbsim_output", -1) != kOutputFormatVersion) continue;
    const std::string state = jsonString(*marker, "state");
    bool ours = false;
    if (state == "staging")
      ours = jsonString(*marker, "destination") == name && jsonString(*marker, "token") == token &&
             jsonInteger(*marker, "pid", -1) == pid;
    else if (state == "complete" || state == "failed")  // previous outputs swapped out by a commit cut short
      ours = unlistedEntries(it->path(), *marker).empty();
    if (ours) stale.emplace_back(it->path(), pid);
  }
  for (const auto& [path, pid] : stale) {
    std::error_code e;
    fs::remove_all(path, e);
    if (e)
      std::fprintf(stderr, "%s: warning: cannot remove %s, left by an earlier run (pid %lld): %s\n",
                   detail::program_name, q(path).c_str(), pid, e.message().c_str());
    else
      std::fprintf(stderr, "%s: removed %s, left behind by an earlier run (pid %lld) that did not finish\n",
                   detail::program_name, q(path).c_str(), pid);
  }
}

/// Puts `src` in place of `dst`. The previous `dst` (fbsim's own, `found` == kOwn) is
/// swapped out and deleted only if it still holds nothing unlisted. @throws runtime_error
/// with `src` and `dst` as they were.
void place(const fs::path& src, const fs::path& dst, Found found, const fs::path& parent, const std::string& name) {
  if (found != Found::kOwn) {
    // Absent or empty: rename(2) fails (ENOTEMPTY, ENOTDIR, EEXIST) rather than replace
    // anything that appeared meanwhile.
    if (::rename(src.c_str(), dst.c_str()) != 0)
      throw std::runtime_error(dst.string() + ": cannot move the outputs into place: " + errnoText(errno));
    return;
  }
  fs::path old;
  if (::renameat2(AT_FDCWD, src.c_str(), AT_FDCWD, dst.c_str(), RENAME_EXCHANGE) == 0) {
    old = src;  // the previous outputs, now under the staging name
  } else {
    const int e = errno;
    if (e != EINVAL && e != ENOSYS && e != ENOTSUP && e != EOPNOTSUPP)
      throw std::runtime_error(dst.string() + ": cannot swap the outputs into place: " + errnoText(e));
    std::string token;
    old = makeUniqueFolder(parent, name, token, /*create=*/false);
    if (::rename(dst.c_str(), old.c_str()) != 0)
      throw std::runtime_error(dst.string() + ": cannot move the previous outputs aside: " + errnoText(errno));
    if (::rename(src.c_str(), dst.c_str()) != 0) {
      const int e2 = errno;
      ::rename(old.c_str(), dst.c_str());
      throw std::runtime_error(dst.string() + ": cannot move the outputs into place: " + errnoText(e2));
    }
  }
  const auto marker = readMarker(old);
  const std::string extra = marker ? unlistedEntries(old, *marker) : std::string("no marker");
  std::error_code ec;
  if (extra.empty()) fs::remove_all(old, ec);
  if (!extra.empty() || ec)
    std::fprintf(stderr, "%s: warning: the previous contents of %s were kept in %s (%s)\n", detail::program_name,
                 q(dst).c_str(), q(old).c_str(), extra.empty() ? ec.message().c_str() : ("they held " + extra).c_str());
}

std::string readSmallFile(int fd) {
  char buf[64] = {};
  const ssize_t n = ::pread(fd, buf, sizeof(buf) - 1, 0);
  std::string s(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

// ---- the lock -------------------------------------------------------------------------

struct StagedDirectory::Lock {
  int fd = -1;
  fs::path file;

  Lock(fs::path lock_file, const std::string& shown) : file(std::move(lock_file)) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      const int f = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
      if (f < 0) {
        const int e = errno;
        if (e == ELOOP)
          throw OutputRefused("--out " + shown + ": the lock file " + q(file) +
                              " is a symbolic link, which fbsim does not follow; remove it");
        throw std::runtime_error("--out " + shown + ": cannot create the lock file " + q(file) + ": " + errnoText(e));
      }
      struct stat st {};
      if (::fstat(f, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(f);
        throw OutputRefused("--out " + shown + ": " + q(file) + " is in the way of the lock file (not a file); remove it");
      }
      if (::flock(f, LOCK_EX | LOCK_NB) != 0) {
        const int e = errno;
        const std::string holder = readSmallFile(f);
        ::close(f);
        if (e == EWOULDBLOCK)
          throw OutputRefused("--out " + shown + ": another run" + (holder.empty() ? "" : " (pid " + holder + ")") +
                              " is writing to this folder now (it holds the lock " + q(file) +
                              "); two runs on one folder would mix their files. Wait until it ends, or choose "
                              "another --out.");
        throw std::runtime_error("--out " + shown + ": cannot lock " + q(file) + ": " + errnoText(e));
      }
      // The previous holder removes the file on release: make sure the file locked is the
      // one at the path now, else lock that one.
      struct stat now {};
      if (::lstat(file.c_str(), &now) == 0 && now.st_dev == st.st_dev && now.st_ino == st.st_ino) {
        fd = f;
        const std::string pid = std::to_string(::getpid()) + "\n";
        if (::ftruncate(fd, 0) == 0) {
          const ssize_t n = ::pwrite(fd, pid.data(), pid.size(), 0);
          (void)n;
        }
        return;
      }
      ::close(f);
    }
    throw std::runtime_error("--out " + shown + ": cannot take the lock " + q(file) + " (it keeps being replaced)");
  }
  ~Lock() {
    if (fd < 0) return;
    // Removed while still held: a run waiting on the old file re-checks and locks a new one.
    struct stat a {}, b {};
    if (::fstat(fd, &a) == 0 && ::lstat(file.c_str(), &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino)
      ::unlink(file.c_str());
    ::close(fd);
  }
  Lock(const Lock&) = delete;
  Lock& operator=(const Lock&) = delete;
};

// ---- StagedDirectory ------------------------------------------------------------------

StagedDirectory::StagedDirectory(std::filesystem::path destination, std::string scenario)
    : scenario_(std::move(scenario)) {
  const Destination d = splitDestination(std::move(destination), "--out");
  destination_ = d.shown;
  parent_ = d.parent;
  name_ = d.name;
  const std::string shown = destination_.string();
  // A quick look first, so that e.g. --out /dev/null is refused without touching /dev.
  if (auto first = inspect(destination_, parent_, "--out", "complete"); !first.refusal.empty())
    throw OutputRefused(first.refusal);
  handlers_ = std::make_unique<InterruptHandlers>();
  std::error_code ec;
  fs::create_directories(parent_, ec);
  if (ec) throw std::runtime_error("--out " + shown + ": cannot create the folder " + q(parent_) + ": " + ec.message());
  lock_file_ = parent_ / ("." + name_ + ".fbsim-lock");
  lock_ = std::make_unique<Lock>(lock_file_, shown);
  // Under the lock: the authoritative check (nothing changes it now but the user).
  if (auto now = inspect(destination_, parent_, "--out", "complete"); !now.refusal.empty())
    throw OutputRefused(now.refusal);
  removeStaleStaging(parent_, name_);
  throwIfInterrupted();
  std::string token;
  staging_ = makeUniqueFolder(parent_, name_, token, /*create=*/true);
  try {
    Json marker;
    marker["fbsim_output"] = kOutputFormatVersion;
    marker["written_by"] = "fbsim";
    marker["state"] = "staging";
    marker["scenario"] = scenario_;
    marker["destination"] = name_;
    marker["pid"] = static_cast<long long>(::getpid());
    marker["token"] = token;
    marker["note"] = "The unfinished outputs of a running fbsim; removed when the run ends, or by the next run on "
                     "the same --out if this one was killed.";
    writeMarker(staging_, marker);
  } catch (...) {
    fs::remove_all(staging_, ec);
    throw;
  }
}

StagedDirectory::~StagedDirectory() {
  if (!committed_ && !kept_ && !staging_.empty()) {
    bool moved = false;
    if (keep_on_failure_ && !interruptRequested()) {
      const fs::path failed = fs::path(destination_.string() + ".failed");
      try {
        writeMarker(staging_, listContents(staging_, scenario_, "failed"));
        const Inspection i = inspect(failed, parent_, "--keep-failed", "failed");
        if (!i.refusal.empty()) throw OutputRefused(i.refusal);
        place(staging_, failed, i.found, parent_, name_);
        std::fprintf(stderr, "%s: what the failed run wrote is in %s\n", detail::program_name, q(failed).c_str());
        moved = true;
      } catch (const std::exception& e) {
        try {
          writeMarker(staging_, listContents(staging_, scenario_, "kept"));
          std::fprintf(stderr, "%s: what the failed run wrote is kept in %s (%s)\n", detail::program_name,
                       q(staging_).c_str(), e.what());
          moved = true;
        } catch (const std::exception&) {
        }
      }
    }
    std::error_code ec;
    if (!moved) fs::remove_all(staging_, ec);
  }
  lock_.reset();
  handlers_.reset();
}

void StagedDirectory::keepOnFailure(bool keep) {
  if (keep) {
    const fs::path failed = fs::path(destination_.string() + ".failed");
    const Inspection i = inspect(failed, parent_, "--keep-failed", "failed");
    if (!i.refusal.empty()) throw OutputRefused(i.refusal);
  }
  keep_on_failure_ = keep;
}

void StagedDirectory::commit() {
  if (committed_ || kept_) throw std::logic_error("StagedDirectory::commit: called twice");
  throwIfInterrupted();
  Json marker = listContents(staging_, scenario_, "complete");
  writeMarker(staging_, marker);
  throwIfInterrupted();
  const Inspection now = inspect(destination_, parent_, "--out", "complete");
  std::string problem = now.refusal.empty() ? std::string() : now.refusal + " (it changed during the run)";
  if (problem.empty()) {
    try {
      place(staging_, destination_, now.found, parent_, name_);
      committed_ = true;
      return;
    } catch (const std::runtime_error& e) {
      problem = e.what();
    }
  }
  // The results are complete: keep them, marked so that no later run removes them.
  marker["state"] = "kept";
  try {
    writeMarker(staging_, marker);
  } catch (const std::exception&) {
  }
  kept_ = true;
  throw OutputRefused(problem + "; the complete results are kept in " + q(staging_) + " (move them where you want)");
}

std::string checkOutputDestination(const std::filesystem::path& destination) {
  try {
    const Destination d = splitDestination(destination, "--out");
    return inspect(d.shown, d.parent, "--out", "complete").refusal;
  } catch (const OutputRefused& e) {
    return e.what();
  }
}

void appendNumber(std::string& out, double value) {
  if (std::isnan(value)) {
    out += "nan";
  } else if (std::isinf(value)) {
    out += value > 0 ? "inf" : "-inf";
  } else {
    // Shortest-form printing of "%.12g" through std::to_chars: the same text as snprintf,
    // several times faster (data.csv is written every step).
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof(buf), value == 0.0 ? 0.0 : value, std::chars_format::general, 12);
    out.append(buf, res.ptr);
  }
}

std::string formatNumber(double value) {
  std::string s;
  appendNumber(s, value);
  return s;
}

double roundForOutput(double value) {
  if (!std::isfinite(value) || value == 0.0) return value;
  // strtod, not stod: stod throws out_of_range for a subnormal result (ERANGE), which
  // strtod returns correctly rounded.
  return std::strtod(formatNumber(value).c_str(), nullptr);
}

CsvWriter::CsvWriter(const std::filesystem::path& path, std::vector<std::string> columns)
    : path_(path), columns_(std::move(columns)) {
  throwIfInterrupted();
  out_.open(path, std::ios::binary);
  if (!out_) throw std::runtime_error(path.string() + ": cannot open for writing");
  for (std::size_t i = 0; i < columns_.size(); ++i) out_ << (i ? "," : "") << columns_[i];
  out_ << '\n';
  const std::size_t block_size = kRowsPerBlock * columns_.size();
  block_.reserve(block_size);
  spare_.resize(kMaxPendingBlocks + 1);
  for (auto& b : spare_) b.reserve(block_size);
  spare_.reserve(kMaxPendingBlocks + 2);
  writer_ = std::thread([this] { writeBlocks(); });
  // The thread's start-up allocations (its text buffer, the allocator's per-thread cache)
  // happen before the first row, not at some later step.
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return ready_; });
}

CsvWriter::~CsvWriter() { stopWriter(true); }

void CsvWriter::stopWriter(bool drop_pending) {
  if (!writer_.joinable()) return;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (drop_pending) pending_count_ = 0;
    stop_ = true;
  }
  changed_.notify_all();
  writer_.join();
}

void CsvWriter::row(const std::vector<double>& values) {
  throwIfInterrupted();  // the run loops' poll for SIGINT / SIGTERM (one relaxed load)
  if (values.size() != columns_.size())
    throw std::invalid_argument(path_.string() + ": row has " + std::to_string(values.size()) + " values, expected " +
                                std::to_string(columns_.size()));
  if (failed_.load(std::memory_order_relaxed)) throw std::runtime_error(path_.string() + ": write failed");
  if (!writer_.joinable()) throw std::logic_error(path_.string() + ": row after close");
  block_.insert(block_.end(), values.begin(), values.end());
  if (block_.size() >= kRowsPerBlock * columns_.size()) submitBlock();
}

void CsvWriter::submitBlock() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return pending_count_ < kMaxPendingBlocks; });
  pending_[(pending_first_ + pending_count_++) % kMaxPendingBlocks] = std::move(block_);
  // (Never empty: kMaxPendingBlocks + 2 blocks, of which at most kMaxPendingBlocks wait,
  // one is being written and this one was just filled.)
  block_ = std::move(spare_.back());
  spare_.pop_back();
  lock.unlock();
  changed_.notify_all();
}

void CsvWriter::writeBlocks() {
  const std::size_t n = columns_.size();
  // A number takes at most 20 characters with its comma ("-1.23456789012e-308,"), so a
  // block's text never outgrows this.
  std::string text;
  text.reserve(kRowsPerBlock * (20 * n + 1));
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    ready_ = true;
  }
  changed_.notify_all();
  for (;;) {
    std::vector<double> block;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return pending_count_ > 0 || stop_; });
      if (pending_count_ == 0) return;  // stop_, and every block written
      block = std::move(pending_[pending_first_]);
      pending_first_ = (pending_first_ + 1) % kMaxPendingBlocks;
      --pending_count_;
    }
    changed_.notify_all();  // a row() waiting for room
    try {
      text.clear();
      for (std::size_t r = 0; r + n <= block.size(); r += n) {
        for (std::size_t i = 0; i < n; ++i) {
          if (i) text += ',';
          appendNumber(text, block[r + i]);
        }
        text += '\n';
      }
      out_.write(text.data(), static_cast<std::streamsize>(text.size()));
      if (!out_) failed_.store(true, std::memory_order_relaxed);
    } catch (...) {  // (bad_alloc: the file is then incomplete, which close() reports)
      failed_.store(true, std::memory_order_relaxed);
    }
    block.clear();
    const std::lock_guard<std::mutex> lock(mutex_);
    spare_.push_back(std::move(block));
  }
}

void CsvWriter::close() {
  if (writer_.joinable()) {
    if (!block_.empty()) submitBlock();
    stopWriter(false);
  }
  out_.flush();
  if (failed_.load() || !out_) throw std::runtime_error(path_.string() + ": write failed");
  out_.close();
}

void writeJson(const std::filesystem::path& path, const Json& j) {
  throwIfInterrupted();
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
  out << j.dump(2) << '\n';
  if (!out) throw std::runtime_error(path.string() + ": write failed");
}

}  // namespace fbsim::scenario
