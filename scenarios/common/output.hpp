#pragma once
// Scenario outputs that are never half-written and never lose a user's files.
//
// A run writes into a staging folder next to its destination (`--out DIR`), which
// replaces DIR only when the run has succeeded (commit). The rules (docs/reliability.md,
// "Outputs"):
//  - DIR may be: absent, an empty folder, or a folder fbsim wrote itself: one holding the
//    marker file ".fbsim-output.json" (state "complete") and nothing but the files and
//    folders that marker lists. Anything else (a file, a device, a symbolic link, a
//    folder with other contents, ".", "..", "/", "", the current folder or one holding
//    it, a mount point) is refused by the constructor, before the run, with OutputRefused
//    saying what is there and what to do.
//  - The staging folder is "<parent>/.<name>.fbsim-staging-<pid>-<16 hex digits>", marked
//    by its own ".fbsim-output.json" (state "staging", pid, token). It is removed when the
//    run fails or is interrupted; one left behind by a killed run is removed by the next
//    run on DIR (only when marked, its name and marker agree, and the lock is free).
//  - An advisory lock, flock(2) on "<parent>/.<name>.fbsim-lock", is held from the
//    constructor to the destructor; a second run on the same DIR is refused at once. The
//    lock file is removed on release (safely: a locker re-checks that the file it locked
//    is still the one at the path).
//  - Commit writes the final marker (the list of what the run wrote), checks DIR again
//    and swaps the staging folder in (renameat2 RENAME_EXCHANGE, else two renames); the
//    previous outputs are then deleted only if they still hold nothing unlisted.
// Numbers are printed with a fixed format, so two runs of one config write the same bytes
// (the marker of a finished folder holds no pid, time or size).

#include "scenarios/common/config.hpp"
#include "scenarios/common/interrupt.hpp"

#include <array>
#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace fbsim::scenario {

/// `--out` (or `--keep-failed`'s folder) cannot be used; the message says what is there
/// and how to proceed. Thrown before anything is written.
class OutputRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The marker file in every folder fbsim writes (outputs, staging, <out>.failed).
inline constexpr const char* kOutputMarker = ".fbsim-output.json";
/// Its format version ("fbsim_output": 1).
inline constexpr int kOutputFormatVersion = 1;

class StagedDirectory {
 public:
  /// Checks `destination`, takes its lock, removes stale staging folders of killed runs,
  /// creates and marks a fresh staging folder, and records SIGINT / SIGTERM from now on
  /// (InterruptHandlers). `scenario` goes into the marker.
  /// @throws OutputRefused (destination unusable, another run holds the lock),
  ///         std::runtime_error (cannot create the folder or the lock file).
  explicit StagedDirectory(std::filesystem::path destination, std::string scenario = "");
  /// Without commit(): removes the staging folder (or moves it to <destination>.failed,
  /// see keepOnFailure); then releases the lock.
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  /// Where to write now.
  [[nodiscard]] const std::filesystem::path& path() const { return staging_; }
  /// --out as given (without a trailing slash).
  [[nodiscard]] const std::filesystem::path& destination() const { return destination_; }
  /// "<parent>/.<name>.fbsim-lock".
  [[nodiscard]] const std::filesystem::path& lockFile() const { return lock_file_; }
  /// Replaces the destination with the staging folder.
  /// @throws Interrupted (a signal arrived: nothing is replaced), OutputRefused (the
  ///         destination changed during the run into something not to replace: the
  ///         results are kept, marked "kept", in path(), and the message says so),
  ///         std::runtime_error (the rename failed: likewise kept).
  void commit();
  /// For diagnosis of a failed run: on destruction without commit(), move the staging
  /// folder to "<destination>.failed" (marked, state "failed"; an earlier one of ours is
  /// replaced) instead of deleting it. Not after an interruption.
  /// @throws OutputRefused when "<destination>.failed" exists and is not fbsim's.
  void keepOnFailure(bool keep);

 private:
  struct Lock;
  std::filesystem::path destination_;
  std::filesystem::path parent_;
  std::string name_;
  std::string scenario_;
  std::filesystem::path staging_;
  std::filesystem::path lock_file_;
  std::unique_ptr<InterruptHandlers> handlers_;
  std::unique_ptr<Lock> lock_;
  bool committed_ = false;
  bool kept_ = false;
  bool keep_on_failure_ = false;
};

/// Why `destination` may not be an output folder ("" when it may: absent, empty, or
/// fbsim's own with nothing else in it). Reads only; no lock taken.
std::string checkOutputDestination(const std::filesystem::path& destination);

/// Formats a double with 12 significant digits ("nan", "inf" spelled out).
std::string formatNumber(double value);
/// formatNumber's text appended to `out` (no temporary string: data.csv's rows).
void appendNumber(std::string& out, double value);

/// data.csv of a run: one row per step. The rows are formatted and written on a thread of
/// the writer's own (formatting 12 significant digits costs about a tenth of a Stewart
/// step), in blocks of rows handed over from the run loop; the file's bytes are those of
/// formatting each row in order on the caller's thread.
class CsvWriter {
 public:
  /// @throws std::runtime_error when the file cannot be opened; Interrupted.
  CsvWriter(const std::filesystem::path& path, std::vector<std::string> columns);
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  /// Without close(): stops the writer thread; rows not yet written are dropped (a run
  /// that failed: its staged folder is discarded).
  ~CsvWriter();
  /// @throws std::invalid_argument when the row has the wrong number of values;
  ///         std::runtime_error when an earlier block could not be written;
  ///         Interrupted when SIGINT / SIGTERM arrived (the poll of the run loops).
  void row(const std::vector<double>& values);
  [[nodiscard]] std::size_t columns() const { return columns_.size(); }
  /// Writes the remaining rows, flushes and closes; @throws std::runtime_error on a write
  /// error.
  void close();

 private:
  static constexpr std::size_t kRowsPerBlock = 128;
  static constexpr std::size_t kMaxPendingBlocks = 4;
  void submitBlock();  // hands block_ to the writer (waits while kMaxPendingBlocks wait)
  void writeBlocks();  // the writer thread
  void stopWriter(bool drop_pending);

  std::filesystem::path path_;
  std::vector<std::string> columns_;
  std::ofstream out_;  // the writer thread's after the header
  std::vector<double> block_;  // rows being filled, row-major
  std::mutex mutex_;
  std::condition_variable changed_;
  // Every block is sized when the writer is made and then only moves between block_, the
  // pending ring, the writer and the spares (kMaxPendingBlocks + 2 in all: a spare is
  // always there when block_ is handed over), so no row allocates.
  std::array<std::vector<double>, kMaxPendingBlocks> pending_;  // filled blocks, a ring
  std::size_t pending_first_ = 0, pending_count_ = 0;
  std::vector<std::vector<double>> spare_;  // written blocks, for reuse
  bool ready_ = false;  // the writer thread has made its own allocations (its text buffer)
  bool stop_ = false;
  std::atomic<bool> failed_{false};
  std::thread writer_;
};

/// Writes JSON with two-space indent and a final newline. @throws std::runtime_error;
/// Interrupted when SIGINT / SIGTERM arrived.
void writeJson(const std::filesystem::path& path, const Json& j);

/// Rounds to 12 significant digits, so summaries print the same on every run.
double roundForOutput(double value);

}  // namespace fbsim::scenario
