// scenarios/common/output: staged output folders (nothing half-written, old outputs kept
// on failure, a user's files never replaced, one run per folder at a time, interrupted
// runs cleaned up), the CSV writer, number formatting and JSON files.

#include "scenarios/common/output.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <csignal>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace fbsim::scenario {
namespace {

namespace fs = std::filesystem;

using fbsim::testing::readFile;
using fbsim::testing::TempDir;
using fbsim::testing::writeFile;

fs::path withSuffix(fs::path p, const char* suffix) {
  p += suffix;
  return p;
}

/// The names in `dir` (hidden ones too).
std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

/// Entries of `dir` that are staging folders or lock files of `name`.
std::set<std::string> leftovers(const fs::path& dir, const std::string& name = "out") {
  std::set<std::string> left;
  for (const auto& n : entries(dir))
    if (n.rfind("." + name + ".fbsim-staging-", 0) == 0 || n == "." + name + ".fbsim-lock") left.insert(n);
  return left;
}

Json marker(const fs::path& dir) { return Json::parse(readFile(dir / kOutputMarker)); }

/// A folder written by fbsim: `files` (relative path -> content) through a committed run.
void makeOwnOutput(const fs::path& dest, const std::map<std::string, std::string>& files) {
  StagedDirectory staged(dest, "test");
  for (const auto& [rel, text] : files) {
    fs::create_directories((staged.path() / rel).parent_path());
    writeFile(staged.path() / rel, text);
  }
  staged.commit();
}

/// The message of the OutputRefused that `make` throws ("" and a test failure if none).
template <class F>
std::string refusal(F make) {
  return fbsim::testing::requiredMessage<OutputRefused>(make, "OutputRefused");
}

// ---------------------------------------------------------------------------------------
// StagedDirectory: staging, commit, failure

TEST(StagedDirectory, NothingAtDestinationUntilCommit) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  {
    StagedDirectory staged(dest, "stewart");
    EXPECT_EQ(staged.destination(), dest);
    // Hidden, unique, beside the destination; marked as fbsim's.
    EXPECT_EQ(staged.path().parent_path(), tmp.path());
    EXPECT_EQ(staged.path().filename().string().rfind(".out.fbsim-staging-" + std::to_string(::getpid()) + "-", 0), 0u)
        << staged.path();
    EXPECT_TRUE(fs::is_directory(staged.path()));
    EXPECT_EQ(entries(staged.path()), std::set<std::string>{kOutputMarker});
    const Json m = marker(staged.path());
    EXPECT_EQ(m["fbsim_output"], 1);
    EXPECT_EQ(m["state"], "staging");
    EXPECT_EQ(m["scenario"], "stewart");
    EXPECT_EQ(m["destination"], "out");
    EXPECT_EQ(m["pid"], ::getpid());
    EXPECT_EQ(staged.lockFile(), tmp.path() / ".out.fbsim-lock");
    EXPECT_TRUE(fs::exists(staged.lockFile()));
    fs::create_directories(staged.path() / "case");
    writeFile(staged.path() / "case" / "data.csv", "t\n0\n");
    EXPECT_FALSE(fs::exists(dest));  // written, not committed
    staged.commit();
    EXPECT_EQ(readFile(dest / "case" / "data.csv"), "t\n0\n");
    EXPECT_FALSE(fs::exists(staged.path()));
  }
  // The final marker lists what the run wrote, and nothing that changes between runs.
  const Json m = marker(dest);
  EXPECT_EQ(m["state"], "complete");
  EXPECT_EQ(m["scenario"], "stewart");
  EXPECT_EQ(m["folders"], Json::array({"case"}));
  EXPECT_EQ(m["files"], Json::array({"case/data.csv"}));
  EXPECT_FALSE(m.contains("pid"));
  // Destruction after commit leaves the outputs alone; no staging folder, no lock file left.
  EXPECT_EQ(entries(tmp.path()), std::set<std::string>{"out"});
}

TEST(StagedDirectory, MarkerIsTheSameForTheSameOutputs) {
  const TempDir tmp;
  makeOwnOutput(tmp.path() / "a", {{"x/data.csv", "1"}, {"summary.json", "{}"}});
  makeOwnOutput(tmp.path() / "b", {{"x/data.csv", "1"}, {"summary.json", "{}"}});
  EXPECT_EQ(readFile(tmp.path() / "a" / kOutputMarker), readFile(tmp.path() / "b" / kOutputMarker));
}

TEST(StagedDirectory, UncommittedRunKeepsOldOutputs) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  makeOwnOutput(dest, {{"summary.json", "old\n"}});
  {
    StagedDirectory staged(dest);
    writeFile(staged.path() / "summary.json", "new, half written");
    // The run fails here: no commit.
  }
  EXPECT_EQ(readFile(dest / "summary.json"), "old\n");
  EXPECT_EQ(entries(tmp.path()), std::set<std::string>{"out"});
}

TEST(StagedDirectory, UncommittedRunOnExceptionKeepsOldOutputs) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  makeOwnOutput(dest, {{"summary.json", "old\n"}});
  try {
    StagedDirectory staged(dest);
    writeFile(staged.path() / "summary.json", "new");
    throw std::runtime_error("diverged");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(readFile(dest / "summary.json"), "old\n");
  EXPECT_EQ(entries(tmp.path()), std::set<std::string>{"out"});
}

TEST(StagedDirectory, CommitReplacesWholeDestination) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  makeOwnOutput(dest, {{"old_case/data.csv", "stale"}, {"summary.json", "old"}});
  {
    StagedDirectory staged(dest);
    writeFile(staged.path() / "summary.json", "new");
    staged.commit();
  }
  EXPECT_EQ(readFile(dest / "summary.json"), "new");
  EXPECT_FALSE(fs::exists(dest / "old_case"));  // replaced, not merged
  EXPECT_EQ(marker(dest)["files"], Json::array({"summary.json"}));
  EXPECT_EQ(entries(tmp.path()), std::set<std::string>{"out"});  // the old tree is gone too
}

TEST(StagedDirectory, EmptyFolderIsUsed) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  fs::create_directories(dest);
  {
    StagedDirectory staged(dest);
    writeFile(staged.path() / "a.txt", "a");
    staged.commit();
  }
  EXPECT_EQ(readFile(dest / "a.txt"), "a");
}

TEST(StagedDirectory, MissingListedFilesAreFine) {
  // The user deleted some of fbsim's outputs: still fbsim's folder.
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  makeOwnOutput(dest, {{"a/data.csv", "1"}, {"b.json", "2"}});
  fs::remove_all(dest / "a");
  EXPECT_EQ(checkOutputDestination(dest), "");
  makeOwnOutput(dest, {{"c.json", "3"}});
  EXPECT_EQ(readFile(dest / "c.json"), "3");
}

TEST(StagedDirectory, KeepOnFailureMovesToFailed) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  makeOwnOutput(dest, {{"summary.json", "old"}});
  const fs::path failed = withSuffix(dest, ".failed");
  {
    StagedDirectory staged(dest);
    staged.keepOnFailure(true);
    writeFile(staged.path() / "from_an_earlier_failure.txt", "x");
  }
  EXPECT_EQ(marker(failed)["state"], "failed");
  {
    StagedDirectory staged(dest);
    staged.keepOnFailure(true);  // the earlier failure is fbsim's: may be replaced
    writeFile(staged.path() / "data.csv", "partial rows");
  }
  EXPECT_EQ(readFile(dest / "summary.json"), "old");  // destination untouched
  EXPECT_EQ(readFile(failed / "data.csv"), "partial rows");
  EXPECT_FALSE(fs::exists(failed / "from_an_earlier_failure.txt"));  // the older failure is replaced
  EXPECT_EQ(entries(tmp.path()), (std::set<std::string>{"out", "out.failed"}));
}

TEST(StagedDirectory, KeepOnFailureDoesNothingAfterCommit) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  {
    StagedDirectory staged(dest);
    staged.keepOnFailure(true);
    writeFile(staged.path() / "a.txt", "a");
    staged.commit();
  }
  EXPECT_EQ(readFile(dest / "a.txt"), "a");
  EXPECT_FALSE(fs::exists(withSuffix(dest, ".failed")));
}

TEST(StagedDirectory, KeepOnFailureRefusesAUsersFailedFolder) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  fs::create_directories(withSuffix(dest, ".failed"));
  writeFile(withSuffix(dest, ".failed") / "mine.txt", "mine");
  {
    StagedDirectory staged(dest);
    const std::string msg = refusal([&] { staged.keepOnFailure(true); });
    EXPECT_CONTAINS(msg, "--keep-failed " + withSuffix(dest, ".failed").string() + ": that is a folder fbsim did not write");
    writeFile(staged.path() / "x", "1");
  }
  EXPECT_EQ(readFile(withSuffix(dest, ".failed") / "mine.txt"), "mine");
  EXPECT_EQ(entries(withSuffix(dest, ".failed")), std::set<std::string>{"mine.txt"});
}

TEST(StagedDirectory, TrailingSlashAndNestedDestination) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "a" / "b" / "out";
  {
    StagedDirectory staged(dest.string() + "/");
    EXPECT_EQ(staged.destination(), dest);
    EXPECT_EQ(staged.path().parent_path(), dest.parent_path());  // beside, not inside, the destination
    writeFile(staged.path() / "x", "1");
    staged.commit();
  }
  EXPECT_EQ(readFile(dest / "x"), "1");
}

TEST(StagedDirectory, UncreatableStagingThrows) {
  const TempDir tmp;
  writeFile(tmp.path() / "file", "not a folder");
  EXPECT_THROW(StagedDirectory(tmp.path() / "file" / "out"), std::runtime_error);
  EXPECT_EQ(readFile(tmp.path() / "file"), "not a folder");
}

// ---------------------------------------------------------------------------------------
// StagedDirectory: what is at --out decides, before the run (issue 13, item 1)

TEST(StagedDirectoryRefuses, AFileUntouched) {
  const TempDir tmp;
  const fs::path f = tmp.path() / "f";
  writeFile(f, "precious\n");
  const std::string msg = refusal([&] { StagedDirectory s(f); });
  EXPECT_CONTAINS(msg, "--out " + f.string() + ": that is a file");
  EXPECT_CONTAINS(msg, "Choose another --out");
  EXPECT_EQ(readFile(f), "precious\n");
  EXPECT_EQ(entries(tmp.path()), std::set<std::string>{"f"});  // no lock, no staging left
}

TEST(StagedDirectoryRefuses, AUsersFolderUntouched) {
  const TempDir tmp;
  const fs::path d = tmp.path() / "d";
  fs::create_directories(d / "thesis");
  writeFile(d / "thesis" / "ch1.tex", "chapter 1");
  const std::string msg = refusal([&] { StagedDirectory s(d); });
  EXPECT_CONTAINS(msg, "that is a folder fbsim did not write (it has no .fbsim-output.json), holding 1 entry: 'thesis'");
  EXPECT_CONTAINS(msg, "choose a new or empty folder");
  EXPECT_EQ(readFile(d / "thesis" / "ch1.tex"), "chapter 1");
  EXPECT_EQ(entries(tmp.path()), std::set<std::string>{"d"});
}

TEST(StagedDirectoryRefuses, FbsimsFolderWithTheUsersFilesInIt) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  makeOwnOutput(dest, {{"case/data.csv", "1"}});
  writeFile(dest / "notes.txt", "mine");
  fs::create_directories(dest / "case" / "plots_by_hand");
  const std::string msg = refusal([&] { StagedDirectory s(dest); });
  EXPECT_CONTAINS(msg, "written by fbsim, but it now also holds what fbsim did not write: ");
  EXPECT_CONTAINS(msg, "'notes.txt'");
  EXPECT_CONTAINS(msg, "'case/plots_by_hand' (a folder)");
  EXPECT_EQ(readFile(dest / "notes.txt"), "mine");
  // A listed name that is now a link (or another type) is not fbsim's either.
  fs::remove(dest / "notes.txt");
  fs::remove(dest / "case" / "plots_by_hand");
  fs::remove(dest / "case" / "data.csv");
  fs::create_symlink(tmp.path(), dest / "case" / "data.csv");
  EXPECT_CONTAINS(checkOutputDestination(dest), "'case/data.csv' (a symbolic link)");
}

TEST(StagedDirectoryRefuses, ForgedUnfinishedOrNewerMarkers) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  fs::create_directories(dest);
  writeFile(dest / "data.csv", "mine");
  writeFile(dest / kOutputMarker, "not json");
  EXPECT_CONTAINS(checkOutputDestination(dest), "fbsim did not write");
  writeFile(dest / kOutputMarker, R"({"fbsim_output": 2, "state": "complete", "files": ["data.csv"]})");
  EXPECT_CONTAINS(checkOutputDestination(dest), "written by a newer fbsim (output format 2");
  writeFile(dest / kOutputMarker, R"({"fbsim_output": 1, "state": "staging", "files": ["data.csv"]})");
  EXPECT_CONTAINS(checkOutputDestination(dest), "in state 'staging'");
  writeFile(dest / kOutputMarker, R"({"fbsim_output": 1, "state": "complete", "files": ["data.csv"]})");
  EXPECT_EQ(checkOutputDestination(dest), "");  // that one is fbsim's
  EXPECT_EQ(readFile(dest / "data.csv"), "mine");
}

TEST(StagedDirectoryRefuses, DotDotDotRootAndEmpty) {
  const TempDir tmp;
  writeFile(tmp.path() / "keep.txt", "x");
  for (const std::string& p : {std::string("."), std::string("./"), std::string(".."), (tmp.path() / ".").string(),
                              (tmp.path() / "..").string(), (tmp.path() / "sub" / "..").string()}) {
    const std::string msg = refusal([&] { StagedDirectory s(p); });
    EXPECT_TRUE(msg.find("names the current folder") != std::string::npos ||
                msg.find("names a parent folder") != std::string::npos)
        << p << ": " << msg;
  }
  EXPECT_CONTAINS(refusal([] { StagedDirectory s("/"); }), "--out /: that is the root folder");
  EXPECT_CONTAINS(refusal([] { StagedDirectory s("//"); }), "root folder");
  EXPECT_CONTAINS(refusal([] { StagedDirectory s(""); }), "--out '': an empty path names no folder");
  EXPECT_EQ(entries(tmp.path()), std::set<std::string>{"keep.txt"});
}

TEST(StagedDirectoryRefuses, TheCurrentFolderByAnyName) {
  const TempDir tmp;
  const fs::path here = tmp.path() / "here";
  fs::create_directories(here);  // empty: would otherwise be usable
  const fs::path before = fs::current_path();
  fs::current_path(here);
  const std::string msg = checkOutputDestination(here);
  const std::string parent_msg = checkOutputDestination(tmp.path());
  fs::current_path(before);
  EXPECT_CONTAINS(msg, "that is the current folder or holds it");
  EXPECT_NE(parent_msg, "");
  EXPECT_EQ(checkOutputDestination(here), "");  // from elsewhere, an empty folder is fine
}

TEST(StagedDirectoryRefuses, DevicesUntouched) {
  if (!fs::exists("/dev/null")) GTEST_SKIP() << "no /dev/null";
  const std::string msg = refusal([] { StagedDirectory s("/dev/null"); });
  EXPECT_CONTAINS(msg, "--out /dev/null: that is a character device");
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_FALSE(fs::exists("/dev/.null.fbsim-lock"));  // refused before the lock is taken
}

TEST(StagedDirectoryRefuses, SymbolicLinksWhereverTheyPoint) {
  const TempDir tmp;
  fs::create_directories(tmp.path() / "target");
  writeFile(tmp.path() / "target" / "x", "t");
  fs::create_directory(tmp.path() / "empty_target");
  fs::create_directory_symlink(tmp.path() / "target", tmp.path() / "to_dir");
  fs::create_directory_symlink(tmp.path() / "empty_target", tmp.path() / "to_empty_dir");
  fs::create_symlink(tmp.path() / "target" / "x", tmp.path() / "to_file");
  fs::create_symlink(tmp.path() / "nowhere", tmp.path() / "dangling");
  for (const char* link : {"to_dir", "to_empty_dir", "to_file", "dangling"}) {
    const std::string msg = refusal([&] { StagedDirectory s(tmp.path() / link); });
    EXPECT_CONTAINS(msg, "that is a symbolic link (to '");
    EXPECT_TRUE(fs::is_symlink(tmp.path() / link)) << link;
  }
  EXPECT_EQ(readFile(tmp.path() / "target" / "x"), "t");
  EXPECT_TRUE(fs::is_empty(tmp.path() / "empty_target"));
  EXPECT_FALSE(fs::exists(tmp.path() / "nowhere"));
}

TEST(StagedDirectoryRefuses, NothingOfTheUsersBesideTheDestination) {
  // Item 1: the user's own res.partial (the old staging name) and any other neighbour.
  const TempDir tmp;
  const fs::path dest = tmp.path() / "res";
  fs::create_directories(tmp.path() / "res.partial");
  writeFile(tmp.path() / "res.partial" / "notes.txt", "mine");
  writeFile(tmp.path() / ".res.fbsim-staging", "mine too");  // a name like ours, but not ours
  makeOwnOutput(dest, {{"x", "1"}});
  makeOwnOutput(dest, {{"y", "2"}});
  EXPECT_EQ(readFile(tmp.path() / "res.partial" / "notes.txt"), "mine");
  EXPECT_EQ(readFile(tmp.path() / ".res.fbsim-staging"), "mine too");
  EXPECT_EQ(entries(tmp.path()), (std::set<std::string>{"res", "res.partial", ".res.fbsim-staging"}));
}

// ---------------------------------------------------------------------------------------
// StagedDirectory: one run per folder (issue 13, item 2)

TEST(StagedDirectoryLock, SecondRunOnTheSameFolderIsRefused) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  {
    StagedDirectory first(dest);
    writeFile(first.path() / "a", "first");
    const std::string msg = refusal([&] { StagedDirectory second(dest); });
    EXPECT_CONTAINS(msg, "--out " + dest.string() + ": another run (pid " + std::to_string(::getpid()) +
                             ") is writing to this folder now (it holds the lock '" + (tmp.path() / ".out.fbsim-lock").string());
    EXPECT_CONTAINS(msg, "Wait until it ends, or choose another --out");
    EXPECT_TRUE(fs::exists(first.path() / "a"));  // the refused run did not touch the first's staging
    first.commit();
  }
  EXPECT_EQ(readFile(dest / "a"), "first");
  EXPECT_FALSE(fs::exists(tmp.path() / ".out.fbsim-lock"));  // released and removed
  // Free again.
  makeOwnOutput(dest, {{"b", "second"}});
  EXPECT_EQ(readFile(dest / "b"), "second");
}

TEST(StagedDirectoryLock, SameFolderThroughAnotherPathIsRefused) {
  const TempDir tmp;
  fs::create_directories(tmp.path() / "real");
  fs::create_directory_symlink(tmp.path() / "real", tmp.path() / "alias");
  StagedDirectory first(tmp.path() / "real" / "out");
  EXPECT_CONTAINS(refusal([&] { StagedDirectory s(tmp.path() / "alias" / "out"); }), "another run");
  EXPECT_CONTAINS(refusal([&] { StagedDirectory s(tmp.path() / "real" / "." / "out"); }), "another run");
  // Another folder in the same place is independent.
  StagedDirectory other(tmp.path() / "real" / "out2");
}

TEST(StagedDirectoryLock, SecondProcessIsRefused) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  StagedDirectory first(dest);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    int rc = 0;
    try {
      StagedDirectory second(dest);
      rc = 1;
    } catch (const OutputRefused& e) {
      rc = std::string(e.what()).find("another run") != std::string::npos ? 42 : 2;
    } catch (...) {
      rc = 3;
    }
    ::_exit(rc);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 42);
}

TEST(StagedDirectoryLock, LinkAtTheLockPathIsNotFollowed) {
  const TempDir tmp;
  writeFile(tmp.path() / "victim", "mine");
  fs::create_symlink(tmp.path() / "victim", tmp.path() / ".out.fbsim-lock");
  EXPECT_CONTAINS(refusal([&] { StagedDirectory s(tmp.path() / "out"); }), "is a symbolic link, which fbsim does not follow");
  EXPECT_EQ(readFile(tmp.path() / "victim"), "mine");
}

TEST(StagedDirectoryLock, DestinationChangedDuringTheRunKeepsTheResults) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  fs::path kept;
  {
    StagedDirectory staged(dest);
    writeFile(staged.path() / "data.csv", "results");
    writeFile(dest, "the user's file, created during the run");
    const std::string msg = refusal([&] { staged.commit(); });
    EXPECT_CONTAINS(msg, "that is a file");
    EXPECT_CONTAINS(msg, "(it changed during the run); the complete results are kept in '" + staged.path().string());
    kept = staged.path();
  }
  EXPECT_EQ(readFile(dest), "the user's file, created during the run");
  EXPECT_EQ(readFile(kept / "data.csv"), "results");
  EXPECT_EQ(marker(kept)["state"], "kept");
  // A later run does not remove kept results (not a stale staging folder).
  fs::remove(dest);
  makeOwnOutput(dest, {{"x", "1"}});
  EXPECT_TRUE(fs::exists(kept / "data.csv"));
}

// ---------------------------------------------------------------------------------------
// StagedDirectory: killed and interrupted runs (issue 13, item 11)

TEST(StagedDirectoryStale, KilledRunsStagingIsRemovedByTheNextRun) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  makeOwnOutput(dest, {{"summary.json", "old"}});
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    StagedDirectory staged(dest);
    writeFile(staged.path() / "data.csv", "half");
    ::raise(SIGKILL);  // no destructor, no cleanup
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  std::set<std::string> left = leftovers(tmp.path());
  ASSERT_EQ(left.size(), 2u);  // the killed run's staging folder and its (now free) lock file
  ASSERT_EQ(left.count(".out.fbsim-lock"), 1u);
  left.erase(".out.fbsim-lock");
  const fs::path stale = tmp.path() / *left.begin();
  EXPECT_EQ(stale.filename().string(),
            ".out.fbsim-staging-" + std::to_string(child) + "-" + marker(stale)["token"].get<std::string>());
  EXPECT_EQ(readFile(stale / "data.csv"), "half");
  // Not ours: a staging-like name without a marker, and one whose marker does not match it.
  const fs::path unmarked = tmp.path() / ".out.fbsim-staging-1-0123456789abcdef";
  const fs::path mismatched = tmp.path() / ".out.fbsim-staging-2-0123456789abcdef";
  fs::create_directories(unmarked);
  writeFile(unmarked / "mine", "1");
  fs::create_directories(mismatched);
  writeFile(mismatched / kOutputMarker, R"({"fbsim_output": 1, "state": "staging", "destination": "out", "pid": 2, "token": "ffffffffffffffff"})");
  {
    StagedDirectory next(dest);
    EXPECT_EQ(leftovers(tmp.path()), (std::set<std::string>{next.path().filename().string(), ".out.fbsim-lock",
                                                             unmarked.filename().string(), mismatched.filename().string()}));
  }
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_EQ(readFile(dest / "summary.json"), "old");
  EXPECT_EQ(readFile(unmarked / "mine"), "1");
  EXPECT_TRUE(fs::exists(mismatched / kOutputMarker));
}

TEST(StagedDirectoryStale, SwappedOutOldOutputsAreRemoved) {
  // A commit cut short after the swap leaves the previous outputs under a staging name.
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  makeOwnOutput(tmp.path() / "old", {{"a.csv", "1"}});
  fs::rename(tmp.path() / "old", tmp.path() / ".out.fbsim-staging-99-00000000000000aa");
  makeOwnOutput(dest, {{"b.csv", "2"}});
  EXPECT_EQ(entries(tmp.path()), std::set<std::string>{"out"});
}

class InterruptTest : public ::testing::Test {
 protected:
  void SetUp() override { resetInterrupt(); }
  void TearDown() override { resetInterrupt(); }
};

TEST_F(InterruptTest, SigintStopsAtTheNextRowAndCleansUp) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  makeOwnOutput(dest, {{"summary.json", "old"}});
  int status = 0;
  try {
    StagedDirectory staged(dest);
    CsvWriter csv(staged.path() / "data.csv", {"t"});
    csv.row({0.0});
    ::raise(SIGINT);  // recorded by the handler, the process goes on
    EXPECT_EQ(interruptSignal(), SIGINT);
    EXPECT_TRUE(interruptRequested());
    csv.row({1.0});  // the poll
    ADD_FAILURE() << "not interrupted";
  } catch (const Interrupted& e) {
    status = e.exitStatus();
  }
  EXPECT_EQ(status, 130);
  EXPECT_EQ(readFile(dest / "summary.json"), "old");
  EXPECT_EQ(entries(tmp.path()), std::set<std::string>{"out"});  // staging and lock gone
  // The handlers are gone with the StagedDirectory: the default disposition is back.
  struct sigaction now {};
  ASSERT_EQ(::sigaction(SIGINT, nullptr, &now), 0);
  EXPECT_EQ(now.sa_handler, SIG_DFL);
}

TEST_F(InterruptTest, SigtermStopsWritesAndCommit) {
  const TempDir tmp;
  const fs::path dest = tmp.path() / "out";
  {
    StagedDirectory staged(dest);
    staged.keepOnFailure(true);  // not for an interruption
    ::raise(SIGTERM);
    EXPECT_EQ(interruptSignal(), SIGTERM);
    try {
      writeJson(staged.path() / "summary.json", Json::object());
      ADD_FAILURE() << "writeJson went on";
    } catch (const Interrupted& e) {
      EXPECT_EQ(e.exitStatus(), 143);
    }
    EXPECT_THROW(CsvWriter(staged.path() / "data.csv", {"t"}), Interrupted);
    EXPECT_THROW(staged.commit(), Interrupted);
  }
  EXPECT_TRUE(fs::is_empty(tmp.path()));  // no outputs, no .failed, no staging, no lock
}

TEST_F(InterruptTest, IgnoredSignalStaysIgnored) {
  const TempDir tmp;
  struct sigaction ignore {}, previous {};
  ignore.sa_handler = SIG_IGN;
  ASSERT_EQ(::sigaction(SIGINT, &ignore, &previous), 0);
  {
    StagedDirectory staged(tmp.path() / "out");
    ::raise(SIGINT);
    EXPECT_FALSE(interruptRequested());
  }
  ::sigaction(SIGINT, &previous, nullptr);
}

TEST_F(InterruptTest, NestedHandlersRestoreOnlyAtTheLast) {
  const TempDir tmp;
  {
    StagedDirectory a(tmp.path() / "a");
    {
      StagedDirectory b(tmp.path() / "b");
    }
    ::raise(SIGTERM);  // still handled: a is alive
    EXPECT_EQ(interruptSignal(), SIGTERM);
  }
  struct sigaction now {};
  ASSERT_EQ(::sigaction(SIGTERM, nullptr, &now), 0);
  EXPECT_EQ(now.sa_handler, SIG_DFL);
}

// ---------------------------------------------------------------------------------------
// Numbers

TEST(FormatNumber, TwelveSignificantDigits) {
  EXPECT_EQ(formatNumber(0.1), "0.1");
  EXPECT_EQ(formatNumber(1.0 / 3.0), "0.333333333333");
  EXPECT_EQ(formatNumber(2.0 / 3.0), "0.666666666667");  // rounded, not cut
  EXPECT_EQ(formatNumber(123456789012.4), "123456789012");
  EXPECT_EQ(formatNumber(1234567890123.0), "1.23456789012e+12");
  EXPECT_EQ(formatNumber(-2.5e-7), "-2.5e-07");
  EXPECT_EQ(formatNumber(42.0), "42");
  EXPECT_EQ(formatNumber(0.1 + 0.2), "0.3");  // 0.30000000000000004 at 17 digits
}

TEST(FormatNumber, NonFiniteSpelledOut) {
  EXPECT_EQ(formatNumber(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(formatNumber(-std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(formatNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(formatNumber(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST(FormatNumber, NoNegativeZero) {
  EXPECT_EQ(formatNumber(0.0), "0");
  EXPECT_EQ(formatNumber(-0.0), "0");
  EXPECT_EQ(formatNumber(-1e-300 * 1e-300), "0");  // underflows to -0
  EXPECT_EQ(formatNumber(-1e-300), "-1e-300");     // tiny but not zero keeps its sign
}

TEST(RoundForOutput, RoundsToTwelveDigits) {
  EXPECT_EQ(roundForOutput(0.1 + 0.2), 0.3);
  EXPECT_EQ(roundForOutput(2.0 / 3.0), 0.666666666667);
  EXPECT_EQ(roundForOutput(-1234567.8901234567), -1234567.89012);
  EXPECT_EQ(roundForOutput(5.0), 5.0);
  // Idempotent: rounding twice changes nothing.
  EXPECT_EQ(roundForOutput(roundForOutput(1.0 / 7.0)), roundForOutput(1.0 / 7.0));
  // Its text form is the formatted number.
  EXPECT_EQ(formatNumber(roundForOutput(1.0 / 7.0)), formatNumber(1.0 / 7.0));
}

TEST(RoundForOutput, NonFiniteAndZeroPassThrough) {
  EXPECT_TRUE(std::isnan(roundForOutput(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_EQ(roundForOutput(std::numeric_limits<double>::infinity()), std::numeric_limits<double>::infinity());
  EXPECT_EQ(roundForOutput(-std::numeric_limits<double>::infinity()), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(roundForOutput(0.0), 0.0);
}

TEST(RoundForOutput, SubnormalValues) {
  // "1e-310" reads back as the double nearest 1e-310, which is the literal itself; the
  // smallest subnormal's 12 digits read back as itself (its neighbours are 0 and 2x).
  EXPECT_EQ(roundForOutput(1e-310), 1e-310);
  EXPECT_EQ(roundForOutput(-1e-310), -1e-310);
  const double tiny = std::numeric_limits<double>::denorm_min();
  EXPECT_EQ(roundForOutput(tiny), tiny);
}

// ---------------------------------------------------------------------------------------
// CSV and JSON files

TEST(CsvWriter, HeaderAndRows) {
  const TempDir tmp;
  const fs::path file = tmp.path() / "data.csv";
  {
    CsvWriter csv(file, {"t", "q_1", "tau_1"});
    EXPECT_EQ(csv.columns(), 3u);
    csv.row({0.0, 0.5, -0.0});
    csv.row({0.001, 1.0 / 3.0, std::numeric_limits<double>::quiet_NaN()});
    csv.close();
  }
  EXPECT_EQ(readFile(file), "t,q_1,tau_1\n0,0.5,0\n0.001,0.333333333333,nan\n");
}

TEST(CsvWriter, RowSizeChecked) {
  const TempDir tmp;
  const fs::path file = tmp.path() / "data.csv";
  CsvWriter csv(file, {"a", "b"});
  try {
    csv.row({1.0});
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("1 values, expected 2"), std::string::npos) << msg;
  }
  EXPECT_THROW(csv.row({1.0, 2.0, 3.0}), std::invalid_argument);
  csv.row({1.0, 2.0});
  csv.close();
  EXPECT_EQ(readFile(file), "a,b\n1,2\n");  // the refused rows wrote nothing
}

TEST(CsvWriter, ManyRowsKeepTheirOrderAndText) {
  // Rows are formatted on the writer's thread in blocks: 1000 rows (several blocks and a
  // partial last one) must give the text of formatting each row in order.
  const TempDir tmp;
  const fs::path file = tmp.path() / "data.csv";
  std::string expected = "t,x,y\n";
  {
    CsvWriter csv(file, {"t", "x", "y"});
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1e3, 1e3);
    for (int k = 0; k < 1000; ++k) {
      const std::vector<double> row{1e-3 * k, u(rng), u(rng) * 1e-9};
      csv.row(row);
      for (std::size_t i = 0; i < row.size(); ++i) expected += (i ? "," : "") + formatNumber(row[i]);
      expected += "\n";
    }
    csv.close();
  }
  EXPECT_EQ(readFile(file), expected);
  // Destroyed without close() (a failed run): no hang, no exception.
  { CsvWriter csv(tmp.path() / "dropped.csv", {"a"}); csv.row({1.0}); }
}

TEST(CsvWriter, WriteErrorIsReported) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  // Writes to /dev/full fail (ENOSPC): row() or close() must say so, naming the file.
  CsvWriter csv("/dev/full", {"a", "b"});
  try {
    for (int k = 0; k < 100000; ++k) csv.row({1.0 * k, 2.0});
    csv.close();
    FAIL() << "no error reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full: write failed"), std::string::npos) << e.what();
  }
}

TEST(CsvWriter, UnopenablePathThrows) {
  const TempDir tmp;
  EXPECT_THROW(CsvWriter(tmp.path() / "no_such_folder" / "data.csv", {"a"}), std::runtime_error);
}

TEST(WriteJson, TwoSpaceIndentAndFinalNewline) {
  const TempDir tmp;
  const fs::path file = tmp.path() / "summary.json";
  Json j;
  j["b"] = 1;
  j["a"] = Json::array({true, 2.5});
  writeJson(file, j);
  const std::string text = readFile(file);
  EXPECT_EQ(text, "{\n  \"b\": 1,\n  \"a\": [\n    true,\n    2.5\n  ]\n}\n");
  EXPECT_EQ(Json::parse(text), j);  // reads back the same
}

TEST(WriteJson, UnopenablePathThrows) {
  const TempDir tmp;
  EXPECT_THROW(writeJson(tmp.path() / "missing" / "x.json", Json::object()), std::runtime_error);
}

}  // namespace
}  // namespace fbsim::scenario
