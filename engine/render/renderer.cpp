#include "engine/render/renderer.hpp"

// OSMesa's GL: the legacy fixed-function pipeline (libOSMesa exports the gl* symbols,
// the GL 1.5 buffer-object entry points included: the context is 2.1 compatibility).
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <unordered_map>

#if defined(__SANITIZE_ADDRESS__)
// OSMesa (Mesa 22) keeps the framebuffer it makes for each colour buffer bound by
// OSMesaMakeCurrent in a list it never frees: a few hundred bytes per renderer, not per
// frame. LeakSanitizer reports them at exit; they are Mesa's, so they are suppressed
// here, in the one object file every program drawing with OSMesa links.
extern "C" const char* __lsan_default_suppressions();  // NOLINT: sanitizer hook
extern "C" const char* __lsan_default_suppressions() { return "leak:libOSMesa.so\n"; }
#endif

namespace fbsim::engine {
namespace {

// ------------------------------------------------------------------ unit meshes
void addTriangle(TriangleMesh& mesh, const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                 const Eigen::Vector3f& na, const Eigen::Vector3f& nb, const Eigen::Vector3f& nc) {
  for (const auto* p : {&a, &b, &c}) {
    mesh.positions.insert(mesh.positions.end(), {p->x(), p->y(), p->z()});
    mesh.bounds.extend(p->cast<double>());
  }
  for (const auto* n : {&na, &nb, &nc}) mesh.normals.insert(mesh.normals.end(), {n->x(), n->y(), n->z()});
}

// Cube [-0.5, 0.5]^3 with flat faces, counter-clockwise seen from outside.
TriangleMesh makeUnitBox() {
  TriangleMesh mesh;
  for (int axis = 0; axis < 3; ++axis) {
    for (const float sign : {-1.0F, 1.0F}) {
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = sign;
      // u, v span the face with u x v = n.
      Eigen::Vector3f u = Eigen::Vector3f::Zero();
      u[(axis + 1) % 3] = 1.0F;
      const Eigen::Vector3f v = n.cross(u);
      const Eigen::Vector3f c = 0.5F * n;
      const Eigen::Vector3f p00 = c - 0.5F * u - 0.5F * v, p10 = c + 0.5F * u - 0.5F * v;
      const Eigen::Vector3f p11 = c + 0.5F * u + 0.5F * v, p01 = c - 0.5F * u + 0.5F * v;
      addTriangle(mesh, p00, p10, p11, n, n, n);
      addTriangle(mesh, p00, p11, p01, n, n, n);
    }
  }
  return mesh;
}

// Cylinder of radius 1 along z from -0.5 to 0.5: smooth side, flat caps.
TriangleMesh makeUnitCylinder(int segments) {
  TriangleMesh mesh;
  const Eigen::Vector3f up(0, 0, 1), down(0, 0, -1);
  const Eigen::Vector3f top(0, 0, 0.5F), bottom(0, 0, -0.5F);
  for (int j = 0; j < segments; ++j) {
    const double a0 = 2.0 * std::numbers::pi * j / segments, a1 = 2.0 * std::numbers::pi * (j + 1) / segments;
    const Eigen::Vector3f r0(static_cast<float>(std::cos(a0)), static_cast<float>(std::sin(a0)), 0.0F);
    const Eigen::Vector3f r1(static_cast<float>(std::cos(a1)), static_cast<float>(std::sin(a1)), 0.0F);
    addTriangle(mesh, r0 + bottom, r1 + bottom, r1 + top, r0, r1, r1);
    addTriangle(mesh, r0 + bottom, r1 + top, r0 + top, r0, r1, r0);
    addTriangle(mesh, top, r0 + top, r1 + top, up, up, up);
    addTriangle(mesh, bottom, r1 + bottom, r0 + bottom, down, down, down);
  }
  return mesh;
}

// Sphere of radius 1 centred on the origin (latitude-longitude tessellation).
TriangleMesh makeUnitSphere(int stacks, int slices) {
  TriangleMesh mesh;
  auto point = [&](int i, int j) {
    const double theta = std::numbers::pi * i / stacks;  // from +z
    const double phi = 2.0 * std::numbers::pi * j / slices;
    return Eigen::Vector3f(static_cast<float>(std::sin(theta) * std::cos(phi)),
                           static_cast<float>(std::sin(theta) * std::sin(phi)), static_cast<float>(std::cos(theta)));
  };
  for (int i = 0; i < stacks; ++i) {
    for (int j = 0; j < slices; ++j) {
      const Eigen::Vector3f a = point(i, j), b = point(i + 1, j), c = point(i + 1, j + 1), d = point(i, j + 1);
      if (i != 0) addTriangle(mesh, a, b, d, a, b, d);
      if (i != stacks - 1) addTriangle(mesh, b, c, d, b, c, d);
    }
  }
  return mesh;
}

// ------------------------------------------------------------------ helpers
std::string itemName(std::size_t index) { return "scene item " + std::to_string(index); }

void checkRgba(const Rgba& c, const char* field) {
  for (const double v : c) {
    if (!(v >= 0.0 && v <= 1.0)) {
      throw std::invalid_argument(std::string("render style: ") + field + " components must be in [0, 1]");
    }
  }
}

// Scale that maps the unit mesh of a shape to the shape, and the mesh to draw.
struct ShapeDraw {
  const TriangleMesh* mesh = nullptr;
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
};

bool positiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

// ------------------------------------------------------------------ style
void validateRenderStyle(const RenderStyle& style) {
  checkRgba(style.background, "background");
  checkRgba(style.ground_rgba_a, "ground_rgba_a");
  checkRgba(style.ground_rgba_b, "ground_rgba_b");
  if (!std::isfinite(style.ground_z)) throw std::invalid_argument("render style: ground_z must be finite");
  if (!positiveFinite(style.ground_half_extent) || !positiveFinite(style.ground_cell)) {
    throw std::invalid_argument("render style: ground_half_extent and ground_cell must be positive");
  }
  const double cells = 2.0 * style.ground_half_extent / style.ground_cell;
  if (cells * cells > 1e6) {
    throw std::invalid_argument("render style: the ground would have " + std::to_string(cells * cells) +
                                " cells (> 1e6): increase ground_cell or reduce ground_half_extent");
  }
  if (style.supersampling < 1 || style.supersampling > 4) {
    throw std::invalid_argument("render style: supersampling must be 1..4, got " +
                                std::to_string(style.supersampling));
  }
}

void to_json(nlohmann::json& j, const RenderStyle& s) {
  j = nlohmann::json{{"background", s.background},
                     {"lighting", s.lighting},
                     {"ground", s.ground},
                     {"ground_z", s.ground_z},
                     {"ground_half_extent", s.ground_half_extent},
                     {"ground_cell", s.ground_cell},
                     {"ground_rgba_a", s.ground_rgba_a},
                     {"ground_rgba_b", s.ground_rgba_b},
                     {"supersampling", s.supersampling}};
}

void from_json(const nlohmann::json& j, RenderStyle& style) {
  if (!j.is_object()) throw std::invalid_argument("render style: expected a JSON object, got " + j.dump());
  RenderStyle s = style;
  auto read = [&j](const char* key, auto& field) {
    if (!j.contains(key)) return;
    try {
      field = j.at(key).get<std::remove_reference_t<decltype(field)>>();
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument(std::string("render style: bad value for '") + key + "': " + e.what());
    }
  };
  constexpr std::array<std::string_view, 9> kKeys{"background",  "lighting",      "ground",
                                                  "ground_z",    "ground_half_extent", "ground_cell",
                                                  "ground_rgba_a", "ground_rgba_b", "supersampling"};
  for (const auto& item : j.items()) {
    if (std::find(kKeys.begin(), kKeys.end(), item.key()) == kKeys.end()) {
      throw std::invalid_argument("render style: unknown key '" + item.key() + "'");
    }
  }
  read("background", s.background);
  read("lighting", s.lighting);
  read("ground", s.ground);
  read("ground_z", s.ground_z);
  read("ground_half_extent", s.ground_half_extent);
  read("ground_cell", s.ground_cell);
  read("ground_rgba_a", s.ground_rgba_a);
  read("ground_rgba_b", s.ground_rgba_b);
  read("supersampling", s.supersampling);
  validateRenderStyle(s);
  style = s;
}

// ------------------------------------------------------------------ renderer
// A mesh uploaded once into a GL buffer object: its (position, normal) pairs made unique,
// interleaved, and its triangles as indices into them, in the mesh's own order (kept on
// the CPU: the triangles that can reach a pixel are chosen per frame, selectTriangles). The
// vertex stage then runs once per distinct vertex instead of three times per triangle,
// and nothing is copied from client memory per frame; the triangles, their order and
// each vertex's numbers are the mesh's, so the rasterised image is the same.
struct GpuMesh {
  GLuint vertices = 0;  // 6 floats per vertex: position, normal
  // The same numbers on the CPU, for the per-frame test of which triangles can reach a
  // pixel (selectTriangles): 3 position floats per vertex, 3 indices per triangle.
  std::vector<float> positions;
  std::vector<GLuint> indices;
  Eigen::Vector3d abs_max = Eigen::Vector3d::Zero();  // largest |coordinate| per axis
};

// The ground checker as one vertex buffer (position and colour per corner, 4 corners a
// cell, drawn as GL_QUADS in the order immediate mode drew them).
struct GpuGround {
  GLuint vertices = 0;  // 3 position floats, 4 colour floats per corner
  GLsizei vertex_count = 0;
};

// The ground as one quad textured with a 2 x 2 checker (drawGroundTextured): its texels
// are the 8-bit colours the cells' quads would get, read back from two probe pixels drawn
// with the cells' own state (probeGroundColours) whenever the modelview changes.
struct TexturedGround {
  bool tried = false;     // set up once; `usable` false: GL refused, the cells are drawn
  bool usable = false;
  GLuint texture = 0;     // 2 x 2 RGBA, GL_NEAREST, GL_REPEAT
  GLuint quad = 0;        // 4 corners: 3 position floats, 2 texture-coordinate floats
  GLuint probe = 0;       // the two probe quads (position and colour, as the cells)
  bool probed = false;
  std::array<GLfloat, 16> probed_view{};   // the modelview (as GL got it) of the texels
  std::array<std::uint8_t, 8> texels{};    // colour A, colour B, RGBA each
};

namespace {
Eigen::Vector3d largestAbsCoordinates(const std::vector<float>& positions) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i + 2 < positions.size(); i += 3) {
    for (std::size_t k = 0; k < 3; ++k) {
      m[static_cast<Eigen::Index>(k)] = std::max(m[static_cast<Eigen::Index>(k)], std::abs(double{positions[i + k]}));
    }
  }
  return m;
}
}  // namespace

struct Renderer::Impl {
  OSMesaContext context = nullptr;
  // Buffers of the meshes drawn so far, by mesh; the shared_ptr keeps a cached mesh
  // alive so that its address cannot be reused by another mesh.
  std::unordered_map<const TriangleMesh*, GpuMesh> gpu_meshes;
  std::vector<std::shared_ptr<const TriangleMesh>> gpu_owned;
  GpuGround ground;
  bool ground_built = false;
  TexturedGround textured;
  bool has_sync = false;                 // GL_ARB_sync: glFenceSync flushes without waiting
  GLuint frame_indices = 0;              // element buffer of the frame's selected triangles
  std::vector<GLuint> frame_index_data;  // its contents, rebuilt each frame
  std::vector<std::array<int, 4>> spans;  // scratch of selectTriangles
  std::vector<std::uint8_t> rgba;  // OSMesa colour buffer, 4 bytes per pixel
  int buffer_width = 0;
  int buffer_height = 0;
  TriangleMesh unit_box = makeUnitBox();
  // 48 segments: facets of a cylinder filling a 480-pixel image are ~30 px wide, and
  // with smooth normals the silhouette error is r (1 - cos(pi/48)) = 0.2 % of r.
  TriangleMesh unit_cylinder = makeUnitCylinder(48);
  TriangleMesh unit_sphere = makeUnitSphere(24, 48);
};

namespace {

ShapeDraw resolveShape(const Geometry& geometry, std::size_t index, MeshCache& cache,
                       const TriangleMesh& box, const TriangleMesh& cylinder, const TriangleMesh& sphere,
                       std::shared_ptr<const TriangleMesh>& keep_alive) {
  ShapeDraw draw;
  if (const auto* b = std::get_if<Box>(&geometry.shape)) {
    if (!(positiveFinite(b->size.x()) && positiveFinite(b->size.y()) && positiveFinite(b->size.z()))) {
      throw std::invalid_argument(itemName(index) + ": box size must be positive and finite");
    }
    draw.mesh = &box;
    draw.scale = b->size;
  } else if (const auto* c = std::get_if<Cylinder>(&geometry.shape)) {
    if (!positiveFinite(c->radius) || !positiveFinite(c->length)) {
      throw std::invalid_argument(itemName(index) + ": cylinder radius and length must be positive and finite");
    }
    draw.mesh = &cylinder;
    draw.scale = Eigen::Vector3d(c->radius, c->radius, c->length);
  } else if (const auto* s = std::get_if<Sphere>(&geometry.shape)) {
    if (!positiveFinite(s->radius)) {
      throw std::invalid_argument(itemName(index) + ": sphere radius must be positive and finite");
    }
    draw.mesh = &sphere;
    draw.scale = Eigen::Vector3d::Constant(s->radius);
  } else {
    const auto& m = std::get<Mesh>(geometry.shape);
    if (!m.scale.allFinite() || (m.scale.array() == 0.0).any()) {
      throw std::invalid_argument(itemName(index) + ": mesh scale must be finite and non-zero for '" + m.path + "'");
    }
    keep_alive = cache.get(m.path);
    draw.mesh = keep_alive.get();
    draw.scale = m.scale;
  }
  return draw;
}

void checkItem(const PlacedGeometry& item, std::size_t index) {
  if (item.geometry == nullptr) throw std::invalid_argument(itemName(index) + ": geometry pointer is null");
  if (!item.X_WG.matrix().allFinite()) throw std::invalid_argument(itemName(index) + ": pose X_WG is not finite");
}

void loadMatrix(const Eigen::Matrix4d& m) { glLoadMatrixd(m.data()); }  // Eigen is column-major like GL

GpuMesh uploadMesh(const TriangleMesh& mesh) {
  const std::size_t n = mesh.vertexCount();
  std::vector<float> interleaved;
  interleaved.reserve(n * 6);
  std::vector<GLuint> indices;
  indices.reserve(n);
  // Vertices equal bit for bit (position and normal) are shared.
  struct Key {
    std::array<std::uint32_t, 6> bits;
    bool operator==(const Key& o) const { return bits == o.bits; }
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::size_t h = 1469598103934665603ULL;
      for (const std::uint32_t b : k.bits) h = (h ^ b) * 1099511628211ULL;
      return h;
    }
  };
  std::unordered_map<Key, GLuint, KeyHash> unique;
  unique.reserve(n);
  for (std::size_t v = 0; v < n; ++v) {
    Key key{};
    std::memcpy(key.bits.data(), mesh.positions.data() + 3 * v, 3 * sizeof(float));
    std::memcpy(key.bits.data() + 3, mesh.normals.data() + 3 * v, 3 * sizeof(float));
    const auto [it, inserted] = unique.try_emplace(key, static_cast<GLuint>(interleaved.size() / 6));
    if (inserted) {
      interleaved.insert(interleaved.end(), mesh.positions.begin() + static_cast<std::ptrdiff_t>(3 * v),
                         mesh.positions.begin() + static_cast<std::ptrdiff_t>(3 * v + 3));
      interleaved.insert(interleaved.end(), mesh.normals.begin() + static_cast<std::ptrdiff_t>(3 * v),
                         mesh.normals.begin() + static_cast<std::ptrdiff_t>(3 * v + 3));
    }
    indices.push_back(it->second);
  }
  GpuMesh gpu;
  glGenBuffers(1, &gpu.vertices);
  glBindBuffer(GL_ARRAY_BUFFER, gpu.vertices);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(interleaved.size() * sizeof(float)), interleaved.data(),
               GL_STATIC_DRAW);
  gpu.positions.reserve(interleaved.size() / 2);
  for (std::size_t v = 0; v < interleaved.size(); v += 6) {
    gpu.positions.insert(gpu.positions.end(), interleaved.begin() + static_cast<std::ptrdiff_t>(v),
                         interleaved.begin() + static_cast<std::ptrdiff_t>(v + 3));
  }
  gpu.indices = std::move(indices);
  gpu.abs_max = largestAbsCoordinates(gpu.positions);
  return gpu;
}

// Appends to `out` the triangles of `mesh` (in their order) that can cover the centre of
// a pixel of the width x height viewport, the others being left out: with one sample per
// pixel, at its centre, a triangle that covers no pixel centre produces no fragment, so
// leaving it out changes no pixel and no depth. Most triangles of a small sphere (2.2 k
// triangles over a hundred pixels) cover none. The test is conservative: a triangle is
// dropped only if all three vertices lie beyond the near plane (w >= z_near: no clipping
// but by the far plane, whose clipped polygon lies inside the projected triangle) and its
// window-space bounding box, widened per vertex by a margin, contains no pixel centre of
// the viewport. The margin covers the rasteriser's snapping to 1/256 pixel (1/64) and the
// difference between this double-precision transform and the GL's float one: a bound
// 2e-6 (|x| + |x/w| |w|) / w on the error of x/w, |x| and |w| being the rows of
// |P| |V M| applied to the mesh's largest |coordinate| (float rounding of the products
// and the sums, ~1e-7 relative, with a factor 10 to spare; the absolute products cover
// the cancellation of the float product P V M).
void selectTriangles(const std::vector<float>& positions, const std::vector<GLuint>& indices,
                     const Eigen::Vector3d& abs_max, const Eigen::Matrix4d& projection,
                     const Eigen::Matrix4d& view_model, double z_near, int width, int height,
                     std::vector<std::array<int, 4>>& spans, std::vector<GLuint>& out) {
  constexpr double kSnap = 1.0 / 64.0;  // [pixel]
  constexpr double kRelative = 2e-6;
  const std::size_t n = positions.size() / 3;
  spans.resize(n);
  const Eigen::Matrix4d M = projection * view_model;
  // The rows |x|, |w| of |P| |V M| |p|, bounded over the mesh by its largest |coordinate|.
  const Eigen::Vector4d bound =
      (projection.cwiseAbs() * view_model.cwiseAbs()) * Eigen::Vector4d(abs_max.x(), abs_max.y(), abs_max.z(), 1.0);
  const double half_w = 0.5 * width, half_h = 0.5 * height;
  // Per vertex and axis, with f = window coordinate - 0.5 (pixel centre k + 0.5 is at
  // f = k) and margin m: L = floor(f - m), H = floor(f + m), clamped to [-1, size - 1].
  // A triangle's widened box [lo, hi] holds a centre k of the viewport iff some integer k
  // in [0, size - 1] has lo < k <= hi (a centre exactly at the widened edge is still m
  // outside the triangle), i.e. iff max H > min L over its vertices (floor and the clamp
  // are monotonic). A vertex before the near plane gets L = -2, H = size: kept.
  // floor of v clamped to [-1, size - 1], without a libm call: clamping first to
  // [-1, size] keeps the truncation in range, and truncation is floor for v >= 0.
  auto clampedFloor = [](double v, int size) {
    const double c = std::clamp(v, -1.0, static_cast<double>(size));
    const int t = static_cast<int>(c);
    return std::min(t - (c < static_cast<double>(t) ? 1 : 0), size - 1);
  };
  auto span = [&clampedFloor](double f, double m, int size, int& lo, int& hi) {
    lo = clampedFloor(f - m, size);
    hi = clampedFloor(f + m, size);
  };
  for (std::size_t v = 0; v < n; ++v) {
    const double px = positions[3 * v], py = positions[3 * v + 1], pz = positions[3 * v + 2];
    const double cx = M(0, 0) * px + M(0, 1) * py + M(0, 2) * pz + M(0, 3);
    const double cy = M(1, 0) * px + M(1, 1) * py + M(1, 2) * pz + M(1, 3);
    const double cw = M(3, 0) * px + M(3, 1) * py + M(3, 2) * pz + M(3, 3);
    std::array<int, 4>& sv = spans[v];
    if (!(cw >= z_near) || !std::isfinite(cx) || !std::isfinite(cy) || !std::isfinite(cw)) {
      sv = {-2, width, -2, height};
      continue;
    }
    const double inv_w = 1.0 / cw;
    const double x = cx * inv_w, y = cy * inv_w;
    span((x + 1.0) * half_w - 0.5, kSnap + kRelative * (bound.x() + std::abs(x) * bound.w()) * inv_w * half_w,
         width, sv[0], sv[1]);
    span((y + 1.0) * half_h - 0.5, kSnap + kRelative * (bound.y() + std::abs(y) * bound.w()) * inv_w * half_h,
         height, sv[2], sv[3]);
  }
  const std::size_t begin = out.size();
  out.resize(begin + indices.size());
  GLuint* dst = out.data() + begin;
  const GLuint* idx = indices.data();
  constexpr std::size_t K = 3;  // indices per triangle
  for (std::size_t t = 0; t + K <= indices.size(); t += K) {
    std::array<int, 4> box = spans[idx[t]];  // min L x, max H x, min L y, max H y
    for (std::size_t k = 1; k < K; ++k) {
      const std::array<int, 4>& sv = spans[idx[t + k]];
      box = {std::min(box[0], sv[0]), std::max(box[1], sv[1]), std::min(box[2], sv[2]), std::max(box[3], sv[3])};
    }
    if (box[1] > box[0] && box[3] > box[2]) {
      for (std::size_t k = 0; k < K; ++k) *dst++ = idx[t + k];
    }
  }
  out.resize(static_cast<std::size_t>(dst - out.data()));
}

// Draws `count` indices from `first` of the frame's element buffer (bound) with the vertices of `mesh`.
void drawMesh(const GpuMesh& mesh, std::size_t first, std::size_t count) {
  glBindBuffer(GL_ARRAY_BUFFER, mesh.vertices);
  glVertexPointer(3, GL_FLOAT, 6 * sizeof(float), nullptr);
  glNormalPointer(GL_FLOAT, 6 * sizeof(float), reinterpret_cast<const void*>(3 * sizeof(float)));  // NOLINT: GL offset
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(count), GL_UNSIGNED_INT,
                 reinterpret_cast<const void*>(first * sizeof(GLuint)));  // NOLINT: GL offset
}

void setupLights(bool lighting) {
  if (!lighting) {
    glDisable(GL_LIGHTING);
    return;
  }
  // Lights are fixed to the camera (positions given with an identity modelview), so
  // every view is lit from the upper left, front, with a dim fill from the right: the
  // faces of a box all get different shades whatever the camera. The fill is kept
  // weak (0.12 against 0.8) so that it does not even out the key light's shading.
  glEnable(GL_LIGHTING);
  const GLfloat ambient[] = {0.22F, 0.22F, 0.22F, 1.0F};
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
  glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_FALSE);
  const GLfloat key_dir[] = {-0.35F, 0.55F, 1.0F, 0.0F};
  const GLfloat key_diffuse[] = {0.80F, 0.80F, 0.80F, 1.0F};
  const GLfloat key_specular[] = {0.35F, 0.35F, 0.35F, 1.0F};
  const GLfloat fill_dir[] = {0.8F, -0.1F, 0.4F, 0.0F};
  const GLfloat fill_diffuse[] = {0.12F, 0.12F, 0.13F, 1.0F};
  const GLfloat black[] = {0.0F, 0.0F, 0.0F, 1.0F};
  glEnable(GL_LIGHT0);
  glLightfv(GL_LIGHT0, GL_POSITION, key_dir);
  glLightfv(GL_LIGHT0, GL_AMBIENT, black);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, key_diffuse);
  glLightfv(GL_LIGHT0, GL_SPECULAR, key_specular);
  glEnable(GL_LIGHT1);
  glLightfv(GL_LIGHT1, GL_POSITION, fill_dir);
  glLightfv(GL_LIGHT1, GL_AMBIENT, black);
  glLightfv(GL_LIGHT1, GL_DIFFUSE, fill_diffuse);
  glLightfv(GL_LIGHT1, GL_SPECULAR, black);
  glEnable(GL_COLOR_MATERIAL);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  const GLfloat specular[] = {0.25F, 0.25F, 0.25F, 1.0F};
  glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, specular);
  glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 32.0F);
}

GpuGround uploadGround(const RenderStyle& style) {
  const int n = static_cast<int>(std::ceil(2.0 * style.ground_half_extent / style.ground_cell - 1e-9));
  const double e = style.ground_half_extent;
  const double z = style.ground_z;
  std::vector<float> data;
  data.reserve(static_cast<std::size_t>(n) * static_cast<std::size_t>(n) * 4U * 7U);
  // The numbers glVertex3d / glColor4d gave immediate mode, converted to float as it did.
  for (int i = 0; i < n; ++i) {
    const double x0 = -e + i * style.ground_cell, x1 = std::min(e, x0 + style.ground_cell);
    for (int k = 0; k < n; ++k) {
      const double y0 = -e + k * style.ground_cell, y1 = std::min(e, y0 + style.ground_cell);
      const Rgba& c = ((i + k) % 2 == 0) ? style.ground_rgba_a : style.ground_rgba_b;
      for (const auto& [x, y] : {std::pair{x0, y0}, std::pair{x1, y0}, std::pair{x1, y1}, std::pair{x0, y1}}) {
        data.insert(data.end(), {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z),
                                 static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]), 1.0F});
      }
    }
  }
  GpuGround ground;
  glGenBuffers(1, &ground.vertices);
  glBindBuffer(GL_ARRAY_BUFFER, ground.vertices);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
  ground.vertex_count = static_cast<GLsizei>(data.size() / 7);
  return ground;
}

// Ground cells: `vertex_count` corners of GL_QUADS (position and colour, 7 floats each)
// from `buffer`, with the ground's normal. The cells and the textured ground's colour
// probe draw through this one path, so the probe gets the cells' state.
void drawCellQuads(GLuint buffer, GLsizei vertex_count) {
  glNormal3d(0.0, 0.0, 1.0);
  glBindBuffer(GL_ARRAY_BUFFER, buffer);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  glVertexPointer(3, GL_FLOAT, 7 * sizeof(float), nullptr);
  glColorPointer(4, GL_FLOAT, 7 * sizeof(float), reinterpret_cast<const void*>(3 * sizeof(float)));  // NOLINT: GL offset
  glDrawArrays(GL_QUADS, 0, vertex_count);
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
}

void drawGround(const GpuGround& ground, const Eigen::Matrix4d& view) {
  loadMatrix(view);
  // Pushed back in depth so that a face lying on the ground (a base plate) wins.
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0F, 1.0F);
  drawCellQuads(ground.vertices, ground.vertex_count);
  glDisable(GL_POLYGON_OFFSET_FILL);
}

// The textured ground's GL objects: the 2 x 2 checker texture, the quad over [-e, e]^2
// with texture coordinates (x + e) / (2 cell), (y + e) / (2 cell) (one texel a cell, so
// texel (i mod 2, k mod 2) is drawn in cell (i, k)), and the probe's vertex buffer.
// `usable` stays false if GL reports an error (e.g. no texture support): the cells are
// drawn then.
void setupTexturedGround(const RenderStyle& style, TexturedGround& t) {
  // No error is pending here (render() throws at the end of a frame for any error of
  // it), so an error below is the texture's or its buffers'.
  t.tried = true;
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
  if (max_size < 2) return;
  glGenTextures(1, &t.texture);
  glBindTexture(GL_TEXTURE_2D, t.texture);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  const std::array<std::uint8_t, 16> zero{};
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 2, 2, 0, GL_RGBA, GL_UNSIGNED_BYTE, zero.data());
  glBindTexture(GL_TEXTURE_2D, 0);
  const auto e = static_cast<float>(style.ground_half_extent);
  const auto z = static_cast<float>(style.ground_z);
  const auto uv = static_cast<float>(style.ground_half_extent / style.ground_cell);  // (e + e) / (2 cell)
  const std::array<float, 20> quad{-e, -e, z, 0.0F, 0.0F, e, -e, z, uv, 0.0F, e, e, z, uv, uv, -e, e, z, 0.0F, uv};
  glGenBuffers(1, &t.quad);
  glBindBuffer(GL_ARRAY_BUFFER, t.quad);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(sizeof(quad)), quad.data(), GL_STATIC_DRAW);
  glGenBuffers(1, &t.probe);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  t.usable = glGetError() == GL_NO_ERROR;
}

// The 8-bit colours of the ground's two cell colours as the cells' quads get them with
// this modelview (`view`, loaded) and the lights set up: lit, the colour of a flat face
// depends only on its normal in the eye frame (directional lights, no local viewer), so
// it is one colour per cell colour over the whole plane. Drawn as two quads covering the
// centres of window pixels (0, 0) and (1, 0) (or (0, 1) in an image one pixel wide), with
// the cells' state (the normal, the colour array, the vertex buffer, GL_QUADS) and an
// identity projection, and read back; before the frame's clear. The vertices are V^-1
// applied to the wanted clip coordinates, so V takes them there. The viewport needs two
// pixels. Returns false if GL reported an error.
bool probeGroundColours(const RenderStyle& style, const Eigen::Matrix4d& view, int width, int height,
                        TexturedGround& t) {
  const Eigen::Matrix4d inverse = view.inverse();
  const bool in_row = width >= 2;  // B's pixel: (1, 0), else (0, 1)
  std::array<float, 8 * 7> data{};
  std::size_t n = 0;
  for (int k = 0; k < 2; ++k) {
    const Rgba& c = k == 0 ? style.ground_rgba_a : style.ground_rgba_b;
    const int px = in_row ? k : 0, py = in_row ? 0 : k;
    const double x0 = 2.0 * (px + 0.25) / width - 1.0, x1 = 2.0 * (px + 0.75) / width - 1.0;
    const double y0 = 2.0 * (py + 0.25) / height - 1.0, y1 = 2.0 * (py + 0.75) / height - 1.0;
    for (const auto& [x, y] : {std::pair{x0, y0}, std::pair{x1, y0}, std::pair{x1, y1}, std::pair{x0, y1}}) {
      const Eigen::Vector4d p = inverse * Eigen::Vector4d(x, y, 0.0, 1.0);
      for (const double v : {p.x() / p.w(), p.y() / p.w(), p.z() / p.w(), c[0], c[1], c[2], 1.0}) {
        data[n++] = static_cast<float>(v);
      }
    }
  }
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glMatrixMode(GL_MODELVIEW);
  loadMatrix(view);
  glDisable(GL_DEPTH_TEST);
  glBindBuffer(GL_ARRAY_BUFFER, t.probe);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(sizeof(data)), data.data(), GL_STREAM_DRAW);
  drawCellQuads(t.probe, 8);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, in_row ? 2 : 1, in_row ? 1 : 2, GL_RGBA, GL_UNSIGNED_BYTE, t.texels.data());
  glEnable(GL_DEPTH_TEST);
  const std::array<std::uint8_t, 16> checker = [&t] {
    std::array<std::uint8_t, 16> c{};
    for (int texel = 0; texel < 4; ++texel) {
      const int colour = (texel == 0 || texel == 3) ? 0 : 1;  // (0, 0) and (1, 1): A
      for (int ch = 0; ch < 4; ++ch) c[4 * texel + ch] = t.texels[4 * colour + ch];
    }
    return c;
  }();
  glBindTexture(GL_TEXTURE_2D, t.texture);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, 2, 2, GL_RGBA, GL_UNSIGNED_BYTE, checker.data());
  glBindTexture(GL_TEXTURE_2D, 0);
  return glGetError() == GL_NO_ERROR;
}

// The ground as one textured quad: unlit, the texel replacing the colour (the probed
// 8-bit colours go to the colour buffer unchanged), with the cells' polygon offset.
void drawGroundTextured(const TexturedGround& t, const Eigen::Matrix4d& view, bool lighting) {
  loadMatrix(view);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0F, 1.0F);
  glDisable(GL_LIGHTING);
  glEnable(GL_TEXTURE_2D);
  glBindTexture(GL_TEXTURE_2D, t.texture);
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
  glBindBuffer(GL_ARRAY_BUFFER, t.quad);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_TEXTURE_COORD_ARRAY);
  glVertexPointer(3, GL_FLOAT, 5 * sizeof(float), nullptr);
  glTexCoordPointer(2, GL_FLOAT, 5 * sizeof(float), reinterpret_cast<const void*>(3 * sizeof(float)));  // NOLINT
  glDrawArrays(GL_QUADS, 0, 4);
  glDisableClientState(GL_TEXTURE_COORD_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  glBindTexture(GL_TEXTURE_2D, 0);
  glDisable(GL_TEXTURE_2D);
  if (lighting) glEnable(GL_LIGHTING);
  glDisable(GL_POLYGON_OFFSET_FILL);
}

// Averages S x S blocks of the RGBA buffer (row 0 at the top) into the RGB image; S is
// a template argument so that the rounded division is by a constant (the same integers).
template <int S>
void downsampleBlocks(const std::vector<std::uint8_t>& rgba, Image& out) {
  const int big_width = out.width * S;
  constexpr unsigned count = static_cast<unsigned>(S * S);
  for (int y = 0; y < out.height; ++y) {
    std::uint8_t* p = out.pixel(0, y);
    for (int x = 0; x < out.width; ++x, p += 3) {
      std::array<unsigned, 3> sum{0, 0, 0};
      for (int dy = 0; dy < S; ++dy) {
        const std::uint8_t* row = rgba.data() + (static_cast<std::size_t>(y * S + dy) * big_width + x * S) * 4U;
        for (int dx = 0; dx < S; ++dx) {
          for (int c = 0; c < 3; ++c) sum[c] += row[dx * 4 + c];
        }
      }
      for (int c = 0; c < 3; ++c) p[c] = static_cast<std::uint8_t>((sum[c] + count / 2) / count);
    }
  }
}

void downsample(const std::vector<std::uint8_t>& rgba, int s, Image& out) {
  switch (s) {
    case 1: {  // RGBA to RGB: 4 bytes copied per pixel, the 4th overwritten by the next pixel
      const std::size_t pixels = static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height);
      const std::uint8_t* src = rgba.data();
      std::uint8_t* dst = out.rgb.data();
      for (std::size_t i = 0; i + 1 < pixels; ++i, src += 4, dst += 3) std::memcpy(dst, src, 4);
      std::memcpy(dst, src, 3);
      return;
    }
    case 2: downsampleBlocks<2>(rgba, out); return;
    case 3: downsampleBlocks<3>(rgba, out); return;
    case 4: downsampleBlocks<4>(rgba, out); return;
    default: throw std::logic_error("Renderer: supersampling outside 1..4");
  }
}

}  // namespace

Renderer::Renderer(RenderStyle style) : impl_(std::make_unique<Impl>()), style_(style) {
  validateRenderStyle(style_);
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_COMPAT_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         2,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         1,
                         0};
  impl_->context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (impl_->context == nullptr) impl_->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (impl_->context == nullptr) {
    throw std::runtime_error(
        "Renderer: OSMesa could not create an offscreen OpenGL context (RGBA, 24-bit depth, "
        "compatibility profile); is libosmesa6 installed and working?");
  }
}

Renderer::~Renderer() {
  if (impl_ && impl_->context != nullptr) OSMesaDestroyContext(impl_->context);
}

Eigen::AlignedBox3d computeSceneBounds(const std::vector<PlacedGeometry>& scene, MeshCache& cache) {
  Eigen::AlignedBox3d bounds;
  for (std::size_t i = 0; i < scene.size(); ++i) {
    checkItem(scene[i], i);
    // Bounds of the drawn shape in its geometry frame G, from the shape's own numbers.
    Eigen::AlignedBox3d local_G;
    const Shape& shape = scene[i].geometry->shape;
    if (const auto* b = std::get_if<Box>(&shape)) {
      local_G = Eigen::AlignedBox3d(-0.5 * b->size, 0.5 * b->size);
    } else if (const auto* c = std::get_if<Cylinder>(&shape)) {
      const Eigen::Vector3d half(c->radius, c->radius, 0.5 * c->length);
      local_G = Eigen::AlignedBox3d(-half, half);
    } else if (const auto* sp = std::get_if<Sphere>(&shape)) {
      local_G = Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-sp->radius), Eigen::Vector3d::Constant(sp->radius));
    } else {
      const auto& m = std::get<Mesh>(shape);
      const Eigen::AlignedBox3d file_bounds = cache.get(m.path)->bounds;
      for (int corner = 0; corner < 8; ++corner) {
        local_G.extend(file_bounds.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)).cwiseProduct(m.scale));
      }
    }
    for (int corner = 0; corner < 8; ++corner) {
      bounds.extend(scene[i].X_WG * local_G.corner(static_cast<Eigen::AlignedBox3d::CornerType>(corner)));
    }
  }
  return bounds;
}

Image Renderer::render(const std::vector<PlacedGeometry>& scene, const Camera& camera) {
  const auto start = std::chrono::steady_clock::now();
  validateCamera(camera);
  const int s = style_.supersampling;
  const int width = camera.width * s;
  const int height = camera.height * s;
  if (width > kMaxImageSize || height > kMaxImageSize) {
    throw std::invalid_argument("Renderer: image " + std::to_string(camera.width) + "x" +
                                std::to_string(camera.height) + " with supersampling " + std::to_string(s) +
                                " exceeds OSMesa's limit of " + std::to_string(kMaxImageSize) + " pixels per edge");
  }

  // Resolve every item before touching GL, so that a bad item throws without a half-drawn frame.
  struct Item {
    ShapeDraw draw;
    Eigen::Matrix4d model;  // geometry frame (scaled unit mesh) in W
    Rgba rgba;
    std::shared_ptr<const TriangleMesh> keep_alive;
    const GpuMesh* gpu = nullptr;
    std::size_t first = 0;  // its selected triangles in the frame's element buffer
    std::size_t count = 0;
  };
  std::vector<Item> items;
  items.reserve(scene.size());
  for (std::size_t i = 0; i < scene.size(); ++i) {
    checkItem(scene[i], i);
    Item item;
    item.draw = resolveShape(*scene[i].geometry, i, meshes_, impl_->unit_box, impl_->unit_cylinder,
                             impl_->unit_sphere, item.keep_alive);
    // X_WG already includes the geometry's offset X_LG in its link (engine/geometry.hpp).
    item.model = scene[i].X_WG.matrix() *
                 Eigen::Vector4d(item.draw.scale.x(), item.draw.scale.y(), item.draw.scale.z(), 1.0).asDiagonal();
    item.rgba = scene[i].geometry->rgba;
    for (double& c : item.rgba) c = std::clamp(std::isfinite(c) ? c : 1.0, 0.0, 1.0);
    items.push_back(std::move(item));
  }

  if (width != impl_->buffer_width || height != impl_->buffer_height) {
    impl_->rgba.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4U, 0);
    impl_->buffer_width = width;
    impl_->buffer_height = height;
  }
  if (OSMesaMakeCurrent(impl_->context, impl_->rgba.data(), GL_UNSIGNED_BYTE, width, height) == GL_FALSE) {
    throw std::runtime_error("Renderer: OSMesaMakeCurrent failed for a " + std::to_string(width) + "x" +
                             std::to_string(height) + " buffer");
  }
  OSMesaPixelStore(OSMESA_Y_UP, 0);  // row 0 of the buffer is the top of the image
  if (gl_renderer_.empty()) {
    const auto* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    gl_renderer_ = name != nullptr ? name : "unknown";
    const auto* extensions = reinterpret_cast<const char*>(glGetString(GL_EXTENSIONS));
    impl_->has_sync =
        extensions != nullptr && std::string_view(extensions).find("GL_ARB_sync") != std::string_view::npos;
  }

  glViewport(0, 0, width, height);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDisable(GL_CULL_FACE);  // files from elsewhere may have inconsistent winding
  glDisable(GL_DITHER);     // dithering would make flat colours differ pixel to pixel
  glShadeModel(GL_SMOOTH);
  glEnable(GL_NORMALIZE);  // non-uniform scales (cylinders, meshes) need renormalised normals

  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  setupLights(style_.lighting);
  const Eigen::Matrix4d view = computeX_CW(camera).matrix();

  // The textured ground's colours, probed (into the buffer, before the clear) when the
  // modelview GL gets differs from the last probe's (lit) or on the first frame (flat).
  // A one-pixel image has no room for the two probe pixels: its ground is the cells.
  bool textured_ground = false;
  if (style_.ground && textured_ground_ && (width >= 2 || height >= 2)) {
    TexturedGround& t = impl_->textured;
    if (!t.tried) setupTexturedGround(style_, t);
    if (t.usable) {
      std::array<GLfloat, 16> gl_view{};
      for (std::size_t i = 0; i < 16; ++i) gl_view[i] = static_cast<GLfloat>(view.data()[i]);
      if (!t.probed || (style_.lighting && gl_view != t.probed_view)) {
        t.probed = probeGroundColours(style_, view, width, height, t);
        t.probed_view = gl_view;
        t.usable = t.probed;
      }
      textured_ground = t.usable;
    }
  }

  glClearColor(static_cast<GLfloat>(style_.background[0]), static_cast<GLfloat>(style_.background[1]),
               static_cast<GLfloat>(style_.background[2]), 1.0F);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  glMatrixMode(GL_PROJECTION);
  const Eigen::Matrix4d projection = computeProjection(camera);
  loadMatrix(projection);
  glMatrixMode(GL_MODELVIEW);

  // Buffer objects of the meshes not drawn before (the context is current from here on).
  auto gpuMesh = [this](const Item& item) -> const GpuMesh& {
    const auto found = impl_->gpu_meshes.find(item.draw.mesh);
    if (found != impl_->gpu_meshes.end()) return found->second;
    if (item.keep_alive) impl_->gpu_owned.push_back(item.keep_alive);
    return impl_->gpu_meshes.emplace(item.draw.mesh, uploadMesh(*item.draw.mesh)).first->second;
  };

  if (textured_ground) {
    drawGroundTextured(impl_->textured, view, style_.lighting);
  } else if (style_.ground) {
    if (!impl_->ground_built) {
      impl_->ground = uploadGround(style_);
      impl_->ground_built = true;
    }
    drawGround(impl_->ground, view);
  }
  if (style_.ground) {
    // Hands the ground to llvmpipe's rasteriser threads now, so that they fill it while
    // this thread transforms and bins the items (a fence flushes without waiting;
    // glFlush would wait, since OSMesa copies the colour buffer out on a flush). The
    // image is the same: the ground is drawn first either way.
    if (impl_->has_sync) glDeleteSync(glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0));
  }

  // The triangles of every item that can reach a pixel, in one element buffer. (The
  // ground's cell quads, when drawn, are all drawn: selecting them, 784 of the bench
  // scene's 1024, did not pay.)
  impl_->frame_index_data.clear();
  for (Item& item : items) {
    item.gpu = &gpuMesh(item);
    item.first = impl_->frame_index_data.size();
    if (select_triangles_) {
      selectTriangles(item.gpu->positions, item.gpu->indices, item.gpu->abs_max, projection, view * item.model,
                      camera.z_near, width, height, impl_->spans, impl_->frame_index_data);
    } else {
      impl_->frame_index_data.insert(impl_->frame_index_data.end(), item.gpu->indices.begin(),
                                     item.gpu->indices.end());
    }
    item.count = impl_->frame_index_data.size() - item.first;
  }
  if (impl_->frame_indices == 0) glGenBuffers(1, &impl_->frame_indices);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, impl_->frame_indices);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(impl_->frame_index_data.size() * sizeof(GLuint)),
               impl_->frame_index_data.data(), GL_STREAM_DRAW);

  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  std::vector<const Item*> transparent;
  for (const Item& item : items) {
    if (item.rgba[3] < 1.0) {
      transparent.push_back(&item);
      continue;
    }
    if (item.count == 0) continue;
    loadMatrix(view * item.model);
    glColor4d(item.rgba[0], item.rgba[1], item.rgba[2], 1.0);
    drawMesh(*item.gpu, item.first, item.count);
  }
  if (!transparent.empty()) {
    // Farthest first (by the distance of the item's origin from the eye), without
    // writing depth, so that overlapping translucent items blend in order.
    std::sort(transparent.begin(), transparent.end(), [&view](const Item* a, const Item* b) {
      return (view * a->model).col(3).z() < (view * b->model).col(3).z();
    });
    // Back faces are culled, or a closed shape would blend twice (its far side, then its
    // near side); this needs outward (counter-clockwise) winding, which a mirroring
    // scale (negative determinant) reverses.
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    for (const Item* item : transparent) {
      if (item->count == 0) continue;
      loadMatrix(view * item->model);
      glFrontFace(item->model.topLeftCorner<3, 3>().determinant() < 0.0 ? GL_CW : GL_CCW);
      glColor4d(item->rgba[0], item->rgba[1], item->rgba[2], item->rgba[3]);
      drawMesh(*item->gpu, item->first, item->count);
    }
    glFrontFace(GL_CCW);
    glDisable(GL_CULL_FACE);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
  }
  glDisableClientState(GL_NORMAL_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
  glFinish();
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR) {
    throw std::runtime_error("Renderer: OpenGL error 0x" + [error] {
      char buf[16];
      std::snprintf(buf, sizeof(buf), "%04x", error);
      return std::string(buf);
    }());
  }

  Image image(camera.width, camera.height);
  downsample(impl_->rgba, s, image);

  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stats_.frames += 1;
  stats_.seconds += elapsed;
  stats_.last_seconds = elapsed;
  return image;
}

}  // namespace fbsim::engine
