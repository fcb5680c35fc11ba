// Offscreen rendering speed at 640x480 for a scene of 30 primitives and meshes: a
// Stewart platform built from the generated meshes (base, platform, 6 legs of housing,
// rod and two joints each) and a two-link arm beside it.
//
//   cmake -S . -B build -DFBSIM_BENCH=ON -DCMAKE_BUILD_TYPE=Release
//   cmake --build build --target bench_renderer && build/bench/bench_renderer
//
// The "fps" counter is rendered frames per second of wall time (docs/rendering.md).

#include "engine/render/frame_recorder.hpp"
#include "engine/render/png_writer.hpp"
#include "engine/render/renderer.hpp"

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

namespace {

using fbsim::engine::Box;
using fbsim::engine::Camera;
using fbsim::engine::Cylinder;
using fbsim::engine::Geometry;
using fbsim::engine::Mesh;
using fbsim::engine::PlacedGeometry;
using fbsim::engine::RenderStyle;
using fbsim::engine::Sphere;

std::string meshPath(const char* name) { return std::string(FBSIM_ASSETS_DIR) + "/meshes/" + name; }

Geometry makeGeometry(fbsim::engine::Shape shape, fbsim::engine::Rgba rgba) {
  Geometry g;
  g.shape = std::move(shape);
  g.rgba = rgba;
  return g;
}

// Pose whose z axis runs from a to b (for legs), origin at a.
Eigen::Isometry3d alongZ(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), b - a).toRotationMatrix();
  X.translation() = a;
  return X;
}

Eigen::Isometry3d at(const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  return X;
}

struct BenchScene {
  std::vector<Geometry> geometries;  // reserved up front: PlacedGeometry points into it
  std::vector<PlacedGeometry> placed;
  Camera camera;

  BenchScene() {
    geometries.reserve(64);
    auto add = [this](Geometry g, const Eigen::Isometry3d& X_WG) {
      geometries.push_back(std::move(g));
      placed.push_back(PlacedGeometry{&geometries.back(), X_WG});
    };
    const fbsim::engine::Rgba steel{0.62, 0.64, 0.68, 1.0}, blue{0.20, 0.40, 0.80, 1.0};
    const fbsim::engine::Rgba orange{0.90, 0.50, 0.15, 1.0}, dark{0.25, 0.25, 0.28, 1.0};
    const double base_r = 1.0, top_r = 0.6, height = 1.1;
    add(makeGeometry(Mesh{meshPath("stewart_base_plate.stl"), {base_r, base_r, 0.06}}, steel), at({0, 0, 0.06}));
    add(makeGeometry(Mesh{meshPath("stewart_platform.stl"), {top_r, top_r, 0.05}}, blue), at({0, 0, height}));
    for (int i = 0; i < 6; ++i) {
      const double deg = std::numbers::pi / 180.0;
      // Base joints in pairs at 120 k +- 15 deg; each leg of a pair leans to a different
      // platform joint pair, at 120 k -+ 45 deg (the classic 6-6 layout).
      const double a_base = (120.0 * (i / 2) + (i % 2 == 0 ? -15.0 : 15.0)) * deg;
      const double a_top = (120.0 * (i / 2) + (i % 2 == 0 ? -45.0 : 45.0)) * deg;
      const Eigen::Vector3d p_base(0.85 * base_r * std::cos(a_base), 0.85 * base_r * std::sin(a_base), 0.1);
      const Eigen::Vector3d p_top(0.85 * top_r * std::cos(a_top), 0.85 * top_r * std::sin(a_top), height);
      const double length = (p_top - p_base).norm();
      add(makeGeometry(Mesh{meshPath("stewart_leg_lower.stl"), {0.09, 0.09, 0.55 * length}}, dark),
          alongZ(p_base, p_top));
      add(makeGeometry(Mesh{meshPath("stewart_leg_upper.stl"), {0.05, 0.05, 0.55 * length}}, steel),
          alongZ(p_base + 0.45 * (p_top - p_base), p_top));
      add(makeGeometry(Mesh{meshPath("ujoint_block.obj"), {0.12, 0.12, 0.12}}, orange), at(p_base));
      add(makeGeometry(Sphere{0.05}, orange), at(p_top));
    }
    // Two-link arm beside the platform.
    add(makeGeometry(Box{{0.3, 0.3, 0.4}}, dark), at({0.0, -2.0, 0.2}));
    add(makeGeometry(Cylinder{0.08, 0.2}, orange), at({0.0, -2.0, 0.5}));
    Eigen::Isometry3d X1 = at({0.0, -2.0, 0.5});
    X1.linear() = Eigen::AngleAxisd(-1.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
    add(makeGeometry(Mesh{meshPath("arm_link.obj"), {0.8, 1.2, 1.2}}, blue), X1);
    Eigen::Isometry3d X2 = at(X1 * Eigen::Vector3d(0.8, 0.0, 0.0));
    X2.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
    add(makeGeometry(Mesh{meshPath("arm_link.obj"), {0.6, 1.0, 1.0}}, blue), X2);

    camera.p_WC = {4.0, -4.5, 2.6};
    camera.p_WT = {0.0, -0.8, 0.6};
    camera.width = 640;
    camera.height = 480;
  }
};

void renderScene(benchmark::State& state, RenderStyle style, bool textured_ground = true) {
  const BenchScene scene;
  fbsim::engine::Renderer renderer(style);
  renderer.setTexturedGround(textured_ground);
  (void)renderer.render(scene.placed, scene.camera);  // load and cache the meshes outside the timing
  renderer.resetStats();
  for (auto _ : state) {
    fbsim::engine::Image image = renderer.render(scene.placed, scene.camera);
    benchmark::DoNotOptimize(image.rgb.data());
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["primitives"] = static_cast<double>(scene.placed.size());
  state.counters["renderer_fps"] = renderer.stats().fps();  // the renderer's own counter
  state.SetLabel(renderer.glRenderer());
}

void BM_Render640x480(benchmark::State& state) { renderScene(state, RenderStyle{}); }
BENCHMARK(BM_Render640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

// The ground as its 1024 cell quads (Renderer::setTexturedGround(false)), to compare with
// the textured quad in the same run.
void BM_Render640x480CellGround(benchmark::State& state) { renderScene(state, RenderStyle{}, false); }
BENCHMARK(BM_Render640x480CellGround)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Render640x480NoGround(benchmark::State& state) {
  RenderStyle style;
  style.ground = false;
  renderScene(state, style);
}
BENCHMARK(BM_Render640x480NoGround)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Render640x480Supersampled2(benchmark::State& state) {
  RenderStyle style;
  style.supersampling = 2;
  renderScene(state, style);
}
BENCHMARK(BM_Render640x480Supersampled2)->Unit(benchmark::kMillisecond)->UseRealTime();

// One recorded frame: render plus PNG encoding and writing (what FrameRecorder does).
void BM_RenderAndWritePng640x480(benchmark::State& state) {
  const BenchScene scene;
  fbsim::engine::Renderer renderer;
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("fbsim_bench_frame_" + std::to_string(::getpid()) + ".png");
  for (auto _ : state) fbsim::engine::writePng(file, renderer.render(scene.placed, scene.camera));
  std::filesystem::remove(file);
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderAndWritePng640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

// A recording as the scenarios make it: FrameRecorder renders on the calling thread and
// encodes on its own (one frame per call). "fps" counts from the first frame until the
// last file is on disk (the queue drained).
void BM_RecordFrames640x480(benchmark::State& state) {
  const BenchScene scene;
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("fbsim_bench_frames_" + std::to_string(::getpid()));
  fbsim::engine::RenderOptions options;
  options.frames_dir = dir;
  options.fps = 1.0;
  options.camera = scene.camera;
  double seconds = 0.0;
  {
    fbsim::engine::FrameRecorder recorder(options);
    double t = 0.0;
    const auto start = std::chrono::steady_clock::now();
    for (auto _ : state) {
      (void)recorder.maybeCapture(t, scene.placed);
      t += 1.0;
    }
    recorder.flush();
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  std::filesystem::remove_all(dir);
  state.counters["fps"] = static_cast<double>(state.iterations()) / seconds;
}
BENCHMARK(BM_RecordFrames640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

// FBSIM_BENCH_DUMP=DIR: before the benchmarks, write the bench scene's images in every
// style the renderer has (lit with ground, no ground, supersampled, flat unlit, with a
// translucent item) to DIR/NAME.png, so that two builds of the renderer can be compared
// pixel by pixel (docs/performance.md, "Rendering").
void dumpImages(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  BenchScene scene;
  fbsim::engine::Geometry glass;
  glass.shape = Sphere{0.35};
  glass.rgba = {0.1, 0.8, 0.3, 0.45};
  std::vector<PlacedGeometry> with_glass = scene.placed;
  with_glass.push_back(PlacedGeometry{&glass, at({0.3, -1.0, 0.5})});
  struct Case {
    const char* name;
    RenderStyle style;
    const std::vector<PlacedGeometry>* items;
  };
  RenderStyle no_ground, ss2, flat, ss3;
  no_ground.ground = false;
  ss2.supersampling = 2;
  ss3.supersampling = 3;
  flat.lighting = false;
  const Case cases[] = {{"default", RenderStyle{}, &scene.placed},   {"no_ground", no_ground, &scene.placed},
                        {"supersampled2", ss2, &scene.placed},      {"supersampled3", ss3, &with_glass},
                        {"flat", flat, &with_glass},                {"translucent", RenderStyle{}, &with_glass}};
  for (const Case& c : cases) {
    fbsim::engine::Renderer renderer(c.style);
    (void)renderer.render(*c.items, scene.camera);  // the second frame, as in the benchmarks
    fbsim::engine::writePng(dir / (std::string(c.name) + ".png"), renderer.render(*c.items, scene.camera));
  }
  std::cout << "bench_renderer: images in " << dir.string() << "\n";
}

// PNG encoding alone of the bench scene's frame, by zlib level and row filter (the
// measurement behind PngEncoding's defaults): args level, filter mask.
void BM_WritePng640x480(benchmark::State& state) {
  const BenchScene scene;
  fbsim::engine::Renderer renderer;
  const fbsim::engine::Image image = renderer.render(scene.placed, scene.camera);
  const fbsim::engine::PngEncoding encoding{static_cast<int>(state.range(0)), static_cast<int>(state.range(1))};
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("fbsim_bench_png_" + std::to_string(::getpid()) + ".png");
  for (auto _ : state) fbsim::engine::writePng(file, image, encoding);
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(file));
  std::filesystem::remove(file);
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_WritePng640x480)
    ->ArgsProduct({{1, 3, 6}, {0x08, 0x10, 0x20, 0x80, 0xF8}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  if (const char* dir = std::getenv("FBSIM_BENCH_DUMP"); dir != nullptr && *dir != '\0') dumpImages(dir);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
