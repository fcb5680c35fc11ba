#pragma once
// Fixtures shared by the tests, one definition each (as MuJoCo's test/fixture.h and
// Pinocchio's buildModels serve their suites). This header is the entry point and needs
// only the standard library and GoogleTest; fixtures that need the project's headers
// have their own, so that a test includes only what it uses:
//   - stewart_test_support.hpp: Stewart geometry presets from assets/, random poses, the
//     platform points placed by hand (independently of control/).
//   - arm2_test_support.hpp:    the two-link arm with hand-checkable parameters.
//   - stewart_chain_fixture.hpp / stewart_chain_checks.hpp: the Bullet Stewart platform
//     stepped open loop, and the closed-chain checks built on it.

#include <gtest/gtest.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>

#include <unistd.h>

/// EXPECT that `text` contains `part`, printing the whole text when it does not.
#define EXPECT_CONTAINS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "message: " << (text)

namespace fbsim::testing {

/// A fresh temporary folder per test (named after the process, suite and test, so
/// parallel ctest runs do not collide), removed when the test ends.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("fbsim_test_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The bytes of a file ("" when it cannot be read).
inline std::string readFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Writes `text` to a file as it is (binary), replacing what was there; whether that went
/// well (most callers write into a folder they made and need not ask).
inline bool writeFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  return out.good();
}

/// writeFile after making the folders above `path`, failing the test if it went wrong.
inline void writeFileMakingFolders(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  ASSERT_TRUE(writeFile(path, text)) << path;
}

/// A copy of the file `source` with the first `from` replaced by `to`, written as
/// dir/<name><source's extension>; its path. Throws when `source` has no `from`.
inline std::filesystem::path writeVariant(const std::filesystem::path& source, const std::filesystem::path& dir,
                                          const std::string& name, const std::string& from, const std::string& to) {
  std::string text = readFile(source);
  const auto pos = text.find(from);
  if (pos == std::string::npos) throw std::runtime_error(source.filename().string() + " has no '" + from + "'");
  text.replace(pos, from.size(), to);
  const std::filesystem::path path = dir / (name + source.extension().string());
  std::ofstream(path) << text;
  return path;
}

/// The message of the `Exception` that `fn()` throws, or `if_none` when it throws nothing
/// (an exception of another type goes on to the caller).
template <class Exception = std::exception, class Fn>
std::string thrownMessage(Fn&& fn, const std::string& if_none = "(nothing thrown)") {
  try {
    fn();
  } catch (const Exception& e) {
    return e.what();
  }
  return if_none;
}

/// The message of the `Exception` that `fn()` must throw: "" and a test failure when it
/// throws another exception or nothing (`name` names `Exception` in the failure).
template <class Exception, class Fn>
std::string requiredMessage(Fn&& fn, const std::string& name) {
  try {
    fn();
  } catch (const Exception& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected " << name << ", got: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected " << name << ", nothing thrown";
  return {};
}

/// A measured number as a property of the current test in the XML report ("%.3e").
inline std::string recordMeasured(const std::string& key, double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", value);
  ::testing::Test::RecordProperty(key, buf);
  return buf;
}

/// recordMeasured, and a "[measured] key = value" line on stdout.
inline void report(const std::string& key, double value) {
  const std::string text = recordMeasured(key, value);
  std::printf("  [measured] %s = %s\n", key.c_str(), text.c_str());
}

}  // namespace fbsim::testing
