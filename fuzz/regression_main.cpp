// Regression mode of the fuzz targets (built when FBSIM_FUZZ is OFF, with the normal
// compiler): calls the target's LLVMFuzzerTestOneInput once on every file named on the
// command line or found in a folder named there (sorted, not recursive), as libFuzzer
// would on a crash input. A crash, a hang (ctest's TIMEOUT) or an exception escaping
// fails the test; the slowest input is printed so that a slow one shows up early.

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<fs::path> inputs;
  for (int a = 1; a < argc; ++a) {
    const fs::path arg(argv[a]);
    if (fs::is_directory(arg)) {
      std::vector<fs::path> files;
      for (const auto& entry : fs::directory_iterator(arg)) {
        if (entry.is_regular_file() && entry.path().filename().string().front() != '.') files.push_back(entry.path());
      }
      std::sort(files.begin(), files.end());
      inputs.insert(inputs.end(), files.begin(), files.end());
    } else if (fs::is_regular_file(arg)) {
      inputs.push_back(arg);
    } else {
      std::cerr << "fuzz regression: no file or folder " << arg << "\n";
      return 2;
    }
  }
  double slowest = 0.0;
  fs::path slowest_input;
  for (const auto& path : inputs) {
    std::ifstream in(path, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::cout << "input " << path.string() << " (" << bytes.size() << " bytes)" << std::endl;
    const auto start = std::chrono::steady_clock::now();
    // A copy of exactly `size` bytes, as libFuzzer passes it (ASan sees reads past it).
    const std::vector<std::uint8_t> data(bytes.begin(), bytes.end());
    (void)LLVMFuzzerTestOneInput(data.data(), data.size());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (seconds > slowest) {
      slowest = seconds;
      slowest_input = path;
    }
  }
  std::cout << inputs.size() << " inputs ran; slowest " << slowest << " s (" << slowest_input.string() << ")\n";
  return inputs.empty() ? 2 : 0;
}
