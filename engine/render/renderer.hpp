#pragma once
// Offscreen renderer on OSMesa (CPU rasteriser, no display, no GPU) for the visual
// geometry of a scene: boxes, cylinders, spheres and meshes, lit, over a ground grid.
// Independent of Bullet: it draws a list of PlacedGeometry seen by a Camera.

#include "engine/render/camera.hpp"
#include "engine/geometry.hpp"
#include "engine/render/image.hpp"
#include "engine/render/mesh_loader.hpp"

#include <nlohmann/json_fwd.hpp>

#include <cstdint>
#include <memory>
#include <vector>

namespace fbsim::engine {

/// How a scene looks, apart from the camera. JSON keys are the field names.
struct RenderStyle {
  Rgba background{0.80, 0.84, 0.88, 1.0};  ///< clear colour (alpha ignored)
  bool lighting = true;   ///< false: flat unlit colours (exact rgba on screen), for tests and masks
  bool ground = true;     ///< draw a checkered ground plane z = ground_z
  double ground_z = 0.0;            ///< [m] height of the ground plane in W
  double ground_half_extent = 4.0;  ///< [m] the ground covers [-e, e]^2 around the origin of W
  double ground_cell = 0.25;        ///< [m] edge of one checker cell
  Rgba ground_rgba_a{0.66, 0.66, 0.64, 1.0};
  Rgba ground_rgba_b{0.56, 0.56, 0.54, 1.0};
  int supersampling = 1;  ///< 1..4: render s times larger and average s x s blocks (anti-aliasing)
};

/// @throws std::invalid_argument naming the field (colours outside [0, 1], non-positive
///         ground sizes, more than 1e6 ground cells, supersampling outside 1..4, or an
///         image that supersampled exceeds kMaxImageSize is checked at render time).
void validateRenderStyle(const RenderStyle& style);
void to_json(nlohmann::json& j, const RenderStyle& style);
/// Absent keys keep their value; unknown keys are errors. @throws std::invalid_argument.
void from_json(const nlohmann::json& j, RenderStyle& style);

/// Frame-rate counter of a renderer: wall-clock time spent in Renderer::render.
struct RenderStats {
  std::int64_t frames = 0;    ///< images rendered
  double seconds = 0.0;       ///< total wall time in render() [s]
  double last_seconds = 0.0;  ///< wall time of the last render() [s]
  [[nodiscard]] double fps() const { return seconds > 0.0 ? static_cast<double>(frames) / seconds : 0.0; }
};

/// World-frame bounds of a scene (meshes loaded through `cache`); empty for an empty scene.
/// @throws as Renderer::render for invalid items.
[[nodiscard]] Eigen::AlignedBox3d computeSceneBounds(const std::vector<PlacedGeometry>& scene, MeshCache& cache);

/// Owns one OSMesa context and its colour/depth buffers. Primitives are drawn from unit
/// meshes scaled per item: Cylinder along its z axis centred on its origin, Box centred,
/// Sphere centred (the meanings of engine/geometry.hpp). Items with alpha < 1 are blended
/// after the opaque ones, farthest first, with back faces culled (so a translucent mesh
/// needs consistent outward winding). Not thread-safe; one renderer per thread.
class Renderer {
 public:
  /// Creates the OSMesa context (legacy compatibility profile, RGBA, 24-bit depth).
  /// @throws std::runtime_error if OSMesa cannot create the context.
  /// @throws std::invalid_argument if the style is invalid.
  explicit Renderer(RenderStyle style = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  Renderer(Renderer&&) = delete;
  Renderer& operator=(Renderer&&) = delete;

  /// Draws the scene as seen by the camera into a camera.width x camera.height image.
  /// Meshes are loaded on first use and cached by path.
  /// @throws std::invalid_argument for an invalid camera, a null geometry pointer, a
  ///         non-finite pose or a non-positive size/scale (the message gives the item's index).
  /// @throws std::runtime_error for a mesh that cannot be loaded (names the file) or if
  ///         the OSMesa context cannot be bound to the image buffer.
  Image render(const std::vector<PlacedGeometry>& scene, const Camera& camera);

  /// Draw only the triangles that can cover a pixel centre (the default; each frame's
  /// selection, renderer.cpp's selectTriangles): with one sample per pixel at its centre
  /// the others produce no fragment, so the image is the same with fewer triangles for the
  /// rasteriser. Off: every triangle is drawn (to check the selection against).
  void setTriangleSelection(bool on) { select_triangles_ = on; }
  [[nodiscard]] bool triangleSelection() const { return select_triangles_; }

  /// Draw the ground checker as one quad with a 2 x 2 texture of the cells' colours (the
  /// default; renderer.cpp's drawGroundTextured) instead of one quad per cell (off, and
  /// the fallback when GL refuses the texture). The texels are the 8-bit colours the
  /// cells get, read back from two probe pixels, so the ground's pixels are the same but
  /// where a pixel centre lies within rounding of a cell edge or the ground's depth ties
  /// with an item's (docs/performance.md, "Rendering").
  void setTexturedGround(bool on) { textured_ground_ = on; }
  [[nodiscard]] bool texturedGround() const { return textured_ground_; }

  [[nodiscard]] const RenderStats& stats() const { return stats_; }
  void resetStats() { stats_ = RenderStats{}; }
  [[nodiscard]] const RenderStyle& style() const { return style_; }
  [[nodiscard]] MeshCache& meshCache() { return meshes_; }
  /// GL_RENDERER string of the context, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
  [[nodiscard]] const std::string& glRenderer() const { return gl_renderer_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RenderStyle style_;
  RenderStats stats_;
  MeshCache meshes_;
  std::string gl_renderer_;
  bool select_triangles_ = true;
  bool textured_ground_ = true;
};

}  // namespace fbsim::engine
