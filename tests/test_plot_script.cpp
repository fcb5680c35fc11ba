// scripts/plot.py: draws a scenario's figures from <out>/<case>/data.csv and skips, with
// a warning, figures whose columns are absent. Runs the script as scenarios do
// (/usr/bin/python3, matplotlib Agg) on a small CSV written here.

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

using fbsim::testing::TempDir;

struct Result {
  int status = -1;
  std::string output;  // stdout and stderr
};

Result runPlot(const std::string& args) {
  const std::string cmd = "/usr/bin/python3 '" + std::string(FBSIM_SCRIPTS_DIR) + "/plot.py' " + args + " 2>&1";
  Result r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe) != nullptr) r.output += buf.data();
  const int status = ::pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

bool isPng(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<char, 8> magic{};
  in.read(magic.data(), magic.size());
  return in.good() && std::string(magic.data(), 8) == "\x89PNG\r\n\x1a\n";
}

void writeCase(const std::filesystem::path& dir, double rate) {
  std::filesystem::create_directories(dir);
  std::ofstream csv(dir / "data.csv");
  csv << "t,X,Y,Z,X_d,Y_d,Z_d\n";
  for (int n = 0; n <= 50; ++n) {
    const double t = 0.02 * n, e = std::exp(-rate * t);
    csv << t << "," << 0.3 * (1 + e) << "," << 0.2 * (1 + e) << "," << 0.6 * (1 + e) << ",0.3,0.2,0.6\n";
  }
}

TEST(PlotScript, DrawsFiguresWhoseColumnsExistAndSkipsTheOthers) {
  const TempDir out;
  writeCase(out.path() / "tcac", 3.0);
  writeCase(out.path() / "ac", 1.0);
  const Result r = runPlot("stewart '" + out.path().string() + "'");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(isPng(out.path() / "figures" / "position.png")) << r.output;
  // No leg-length columns in this CSV: that figure is skipped with a warning.
  EXPECT_FALSE(std::filesystem::exists(out.path() / "figures" / "leg_lengths.png"));
  EXPECT_NE(r.output.find("figure 'leg_lengths' skipped"), std::string::npos) << r.output;
}

TEST(PlotScript, FailsClearlyOnUnknownScenarioOrMissingData) {
  const TempDir out;
  const Result unknown = runPlot("no_such_scenario '" + out.path().string() + "'");
  EXPECT_NE(unknown.status, 0);
  EXPECT_NE(unknown.output.find("unknown scenario"), std::string::npos) << unknown.output;
  const Result empty = runPlot("stewart '" + out.path().string() + "'");
  EXPECT_NE(empty.status, 0);
  EXPECT_NE(empty.output.find("no <case>/data.csv"), std::string::npos) << empty.output;
}

}  // namespace
