#include "scenarios/common/cli.hpp"

#include "scenarios/common/plots.hpp"

#include <system_error>

namespace fbsim::scenario {

bool drawFiguresOrWarn(const char* binary, const std::string& scenario, const std::filesystem::path& dir) {
  try {
    drawFigures(scenario, dir);
    throwIfInterrupted();  // the plot script may have been stopped by the same signal
    return true;
  } catch (const std::exception& e) {
    throwIfInterrupted();
    std::error_code ec;
    std::filesystem::remove_all(dir / "figures", ec);  // inside our own staging folder
    std::fprintf(stderr, "%s: warning: --plots failed: %s; the results are kept without figures (exit status 4)\n",
                 binary, e.what());
    return false;
  }
}

}  // namespace fbsim::scenario
