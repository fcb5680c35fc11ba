// Offscreen rendering: known scenes whose images are predicted by hand with the
// pinhole model (f = (height/2) / tan(fov/2), image centre at (width/2, height/2)).

#include "engine/render/renderer.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

namespace fbsim::engine {
namespace {

constexpr int kWidth = 320;
constexpr int kHeight = 240;
constexpr double kFovDeg = 60.0;
// Focal length in pixels, by hand: 120 / tan(30 deg).
const double kF = (kHeight / 2.0) / std::tan(kFovDeg / 2.0 * std::numbers::pi / 180.0);
constexpr double kCx = kWidth / 2.0;
constexpr double kCy = kHeight / 2.0;

// OpenGL fills the pixels whose centres lie inside a projected edge, so a measured
// extent differs from the exact projected one by less than one pixel.
constexpr double kEdgeTolPx = 1.0;

Camera frontCamera(double height = 0.0) {
  Camera c;
  c.p_WC = {5.0, 0.0, height};  // looking along -x: image right = +y, image up = +z
  c.p_WT = {0.0, 0.0, height};
  c.up_W = {0.0, 0.0, 1.0};
  c.fov_y_deg = kFovDeg;
  c.width = kWidth;
  c.height = kHeight;
  return c;
}

RenderStyle flatStyle() {
  RenderStyle s;
  s.lighting = false;  // exact colours
  s.ground = false;
  s.background = {0.5, 0.5, 0.5, 1.0};
  return s;
}

Geometry makeGeometry(Shape shape, Rgba rgba = {1.0, 0.0, 0.0, 1.0}) {
  Geometry g;
  g.shape = std::move(shape);
  g.rgba = rgba;
  return g;
}

PlacedGeometry place(const Geometry& g, const Eigen::Vector3d& p_WG = Eigen::Vector3d::Zero()) {
  PlacedGeometry placed;
  placed.geometry = &g;
  placed.X_WG = Eigen::Isometry3d::Identity();
  placed.X_WG.translation() = p_WG;
  return placed;
}

bool isRed(const std::uint8_t* p) { return p[0] > 200 && p[1] < 40 && p[2] < 40; }

struct PixelBox {
  int min_x = 1 << 30, min_y = 1 << 30, max_x = -1, max_y = -1, count = 0;
  [[nodiscard]] double width() const { return max_x - min_x + 1; }
  [[nodiscard]] double height() const { return max_y - min_y + 1; }
  [[nodiscard]] double centreX() const { return 0.5 * (min_x + max_x + 1); }  // in pixel-edge coordinates
  [[nodiscard]] double centreY() const { return 0.5 * (min_y + max_y + 1); }
};

PixelBox findPixels(const Image& image, const std::function<bool(const std::uint8_t*)>& match) {
  PixelBox box;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      if (!match(image.pixel(x, y))) continue;
      box.min_x = std::min(box.min_x, x);
      box.max_x = std::max(box.max_x, x);
      box.min_y = std::min(box.min_y, y);
      box.max_y = std::max(box.max_y, y);
      ++box.count;
    }
  }
  return box;
}

TEST(Renderer, RedBoxOnGreyBackgroundHasTheProjectedSizeAndColours) {
  Renderer renderer(flatStyle());
  const Geometry box = makeGeometry(Box{{1.0, 2.0, 1.5}});
  const Image image = renderer.render({place(box)}, frontCamera());
  ASSERT_EQ(image.width, kWidth);
  ASSERT_EQ(image.height, kHeight);

  // Front face x = 0.5 at depth 5 - 0.5 = 4.5 m; half extents 1.0 m (y) and 0.75 m (z).
  const double half_w = kF * 1.0 / 4.5;   // 46.19 px
  const double half_h = kF * 0.75 / 4.5;  // 34.64 px
  const PixelBox red = findPixels(image, isRed);
  EXPECT_NEAR(red.width(), 2.0 * half_w, kEdgeTolPx);
  EXPECT_NEAR(red.height(), 2.0 * half_h, kEdgeTolPx);
  EXPECT_NEAR(red.centreX(), kCx, kEdgeTolPx);
  EXPECT_NEAR(red.centreY(), kCy, kEdgeTolPx);

  // Every pixel well inside is exactly red; every pixel well outside is the background
  // (0.5 -> 127.5 in 8 bits, rounded either way).
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const double u = x + 0.5 - kCx, v = y + 0.5 - kCy;
      const std::uint8_t* p = image.pixel(x, y);
      if (std::abs(u) < half_w - 1.0 && std::abs(v) < half_h - 1.0) {
        ASSERT_TRUE(p[0] == 255 && p[1] == 0 && p[2] == 0) << "x " << x << " y " << y;
      } else if (std::abs(u) > half_w + 1.0 || std::abs(v) > half_h + 1.0) {
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(p[c], 127.5, 0.5) << "x " << x << " y " << y;
      }
    }
  }
}

TEST(Renderer, ImageRightIsCameraRightAndRowZeroIsTheTop) {
  Renderer renderer(flatStyle());
  const Geometry box = makeGeometry(Box{{0.2, 0.4, 0.4}});
  // Camera at +x looking at the origin with z up: world +y is image right, +z is up.
  const Image image = renderer.render({place(box, {0.0, 1.5, 1.0})}, frontCamera());
  const PixelBox red = findPixels(image, isRed);
  ASSERT_GT(red.count, 0);
  // Box x in [-0.1, 0.1] (depth 4.9 to 5.1), y in [1.3, 1.7], z in [0.8, 1.2]. Seen from
  // the origin's side, the silhouette's right edge is the front face's y = 1.7 at depth
  // 4.9, its left edge the near side face's y = 1.3 at its far end, depth 5.1; its top
  // the front face's z = 1.2 at 4.9 and its bottom the lower face's z = 0.8 at 5.1.
  EXPECT_NEAR(red.max_x + 1.0, kCx + kF * 1.7 / 4.9, kEdgeTolPx);
  EXPECT_NEAR(red.min_x, kCx + kF * 1.3 / 5.1, kEdgeTolPx);
  EXPECT_NEAR(red.min_y, kCy - kF * 1.2 / 4.9, kEdgeTolPx);
  EXPECT_NEAR(red.max_y + 1.0, kCy - kF * 0.8 / 5.1, kEdgeTolPx);
}

TEST(Renderer, DrawsAtX_WGWhichAlreadyIncludesTheLinkOffset) {
  // engine/geometry.hpp: PlacedGeometry::X_WG is the geometry frame in W, i.e. the
  // producer has applied X_LG. The renderer must not apply X_LG a second time.
  Renderer renderer(flatStyle());
  Geometry box = makeGeometry(Box{{0.2, 0.4, 0.4}});
  box.X_LG.translation() = Eigen::Vector3d(0.0, 1.5, 0.0);
  const PixelBox red = findPixels(renderer.render({place(box)}, frontCamera()), isRed);
  EXPECT_NEAR(red.centreX(), kCx, kEdgeTolPx);
}

TEST(Renderer, CylinderAlongZAndSphereHaveTheirPerspectiveSilhouettes) {
  Renderer renderer(flatStyle());
  {
    const Geometry cylinder = makeGeometry(Cylinder{0.5, 2.0});
    const PixelBox red = findPixels(renderer.render({place(cylinder)}, frontCamera()), isRed);
    // Sides: tangent rays from a distance D = 5 to the axis: half width f r / sqrt(D^2 - r^2).
    EXPECT_NEAR(red.width(), 2.0 * kF * 0.5 / std::sqrt(25.0 - 0.25), kEdgeTolPx);
    // Top and bottom: the near rims (x = r, z = +-L/2) at depth D - r = 4.5.
    EXPECT_NEAR(red.height(), 2.0 * kF * 1.0 / 4.5, kEdgeTolPx);
  }
  {
    const Geometry sphere = makeGeometry(Sphere{0.8});
    const PixelBox red = findPixels(renderer.render({place(sphere)}, frontCamera()), isRed);
    // Silhouette cone half angle asin(r / D): radius f tan(asin(0.16)) px.
    const double radius = kF * std::tan(std::asin(0.8 / 5.0));
    EXPECT_NEAR(red.width(), 2.0 * radius, kEdgeTolPx);
    EXPECT_NEAR(red.height(), 2.0 * radius, kEdgeTolPx);
  }
}

TEST(Renderer, MeshIsScaledAndPlacedInItsDocumentedFrame) {
  // stewart_leg_lower: along +z from 0 to 1, collar diameter 1 (assets/meshes/README.md).
  // Scaled (0.4, 0.4, 2): z in [0, 2], collar radius 0.2; camera at height 1 looks at its middle.
  Renderer renderer(flatStyle());
  Mesh mesh{std::string(FBSIM_ASSETS_DIR) + "/meshes/stewart_leg_lower.stl", {0.4, 0.4, 2.0}};
  const Geometry leg = makeGeometry(mesh);
  const PixelBox red = findPixels(renderer.render({place(leg)}, frontCamera(1.0)), isRed);
  // Top and bottom collar rims nearest the camera: 1 m above/below the axis at depth 4.8.
  EXPECT_NEAR(red.height(), 2.0 * kF * 1.0 / 4.8, kEdgeTolPx);
  EXPECT_NEAR(red.centreY(), kCy, kEdgeTolPx);
  EXPECT_NEAR(red.width(), 2.0 * kF * 0.2 / std::sqrt(25.0 - 0.04), kEdgeTolPx);
}

TEST(Renderer, SameInputGivesTheSameImage) {
  RenderStyle style;  // lit, ground, supersampled: every code path
  style.supersampling = 2;
  const Geometry box = makeGeometry(Box{{0.5, 0.5, 0.5}});
  const Geometry cylinder = makeGeometry(Cylinder{0.1, 0.8}, {0.2, 0.4, 0.9, 1.0});
  const Geometry glass = makeGeometry(Sphere{0.3}, {0.1, 0.9, 0.2, 0.5});
  const std::vector<PlacedGeometry> scene{place(box, {0, 0, 0.25}), place(cylinder, {0.5, 0.5, 0.4}),
                                          place(glass, {-0.4, 0.3, 0.3})};
  Camera camera;  // the default camera
  Renderer a(style);
  const Image first = a.render(scene, camera);
  const Image second = a.render(scene, camera);
  EXPECT_EQ(first.rgb, second.rgb);
  Renderer b(style);
  EXPECT_EQ(first.rgb, b.render(scene, camera).rgb);
}

TEST(Renderer, TriangleSelectionChangesNoPixel) {
  // Many small and large items at random poses, partly off screen and across the near
  // plane, lit and flat, supersampled or not, opaque and translucent: drawing only the
  // triangles that can reach a pixel centre must give the image of drawing them all, to
  // the byte. (Small spheres are where most triangles are left out.)
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Geometry> shapes;
  for (int i = 0; i < 60; ++i) {
    const double size = 0.002 + 0.05 * (0.5 + 0.5 * u(rng)) * (i % 7 == 0 ? 8.0 : 1.0);
    const Rgba rgba{0.5 + 0.5 * u(rng), 0.5 + 0.5 * u(rng), 0.5 + 0.5 * u(rng), i % 9 == 0 ? 0.5 : 1.0};
    switch (i % 3) {
      case 0: shapes.push_back(makeGeometry(Sphere{size}, rgba)); break;
      case 1: shapes.push_back(makeGeometry(Cylinder{size, 3.0 * size}, rgba)); break;
      default: shapes.push_back(makeGeometry(Box{{size, 2.0 * size, 0.5 * size}}, rgba)); break;
    }
  }
  shapes.push_back(makeGeometry(Mesh{std::string(FBSIM_TESTS_DIR) + "/data/tetrahedron.obj", {0.05, 0.05, 0.05}}));
  for (int round = 0; round < 6; ++round) {
    std::vector<PlacedGeometry> scene;
    for (const Geometry& g : shapes) {
      PlacedGeometry p = place(g, {1.2 * u(rng), 1.2 * u(rng), 0.6 + 0.6 * u(rng)});
      p.X_WG.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
      scene.push_back(p);
    }
    Camera camera;
    camera.p_WC = {2.5 + 0.5 * u(rng), 0.5 * u(rng), 1.0 + 0.5 * u(rng)};
    camera.p_WT = {0.1 * u(rng), 0.1 * u(rng), 0.5};
    camera.width = 160 + 40 * round;
    camera.height = 120 + 30 * round;
    if (round == 5) {
      camera.p_WC = {0.3, 0.2, 0.7};  // inside the cloud: items cross the near plane
      camera.z_near = 0.05;
    }
    RenderStyle style;
    style.lighting = round % 2 == 0;
    style.supersampling = round % 3 == 2 ? 2 : 1;
    Renderer selected(style), all(style);
    all.setTriangleSelection(false);
    ASSERT_TRUE(selected.triangleSelection());
    const Image a = selected.render(scene, camera);
    const Image b = all.render(scene, camera);
    ASSERT_EQ(a.rgb.size(), b.rgb.size());
    std::size_t differing = 0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i) differing += a.rgb[i] != b.rgb[i] ? 1 : 0;
    EXPECT_EQ(differing, 0U) << "round " << round;
  }
}

// Distance in output pixels from the centre of output pixel (x, row) to the nearest
// projected line of the ground's checker (the cell edges and the outer boundary), in the
// GL window frame of the output image (y up; the supersampled buffer scaled back). Each
// line is clipped to the near plane in clip space before the division by w.
double distanceToGroundLines(const RenderStyle& style, const Camera& camera, double x, double row) {
  const Eigen::Matrix4d M = computeProjection(camera) * computeX_CW(camera).matrix();
  const double e = style.ground_half_extent, z = style.ground_z;
  const int n = static_cast<int>(std::ceil(2.0 * e / style.ground_cell - 1e-9));
  const Eigen::Vector2d p(x + 0.5, camera.height - row - 0.5);
  double best = std::numeric_limits<double>::infinity();
  auto segment = [&](const Eigen::Vector3d& a_W, const Eigen::Vector3d& b_W) {
    Eigen::Vector4d a = M * a_W.homogeneous(), b = M * b_W.homogeneous();
    // Keep the part with z_clip >= -w_clip (in front of the near plane).
    const double da = a.z() + a.w(), db = b.z() + b.w();
    if (da < 0.0 && db < 0.0) return;
    if (da < 0.0) a = a + (b - a) * (da / (da - db));
    if (db < 0.0) b = b + (a - b) * (db / (db - da));
    auto window = [&camera](const Eigen::Vector4d& c) {
      return Eigen::Vector2d((c.x() / c.w() + 1.0) * 0.5 * camera.width, (c.y() / c.w() + 1.0) * 0.5 * camera.height);
    };
    const Eigen::Vector2d wa = window(a), wb = window(b);
    const Eigen::Vector2d d = wb - wa;
    const double t = d.squaredNorm() > 0.0 ? std::clamp((p - wa).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (wa + t * d - p).norm());
  };
  for (int i = 0; i <= n; ++i) {
    const double c = std::min(e, -e + i * style.ground_cell);
    segment({c, -e, z}, {c, e, z});
    segment({-e, c, z}, {e, c, z});
  }
  return best;
}

TEST(Renderer, TexturedGroundDiffersFromTheCellsOnlyAtCellEdges) {
  // The ground as one textured quad against its cells drawn one by one: lit and flat,
  // supersampled 1-3, several cameras (high, low and grazing, near the ground and across
  // its edge), other cell sizes, an extent that is not a whole number of cells, another
  // height; items above the ground, one translucent, and plates and posts resting on it
  // (at z = 0: where their sides meet the ground the depths tie, and the polygon offset
  // decides; the quad's depth may differ from the cells' in the last bits, which has not
  // changed a pixel there). Property: a pixel differs only if its centre lies within 0.75
  // output pixel of a projected cell edge (where texture-coordinate rounding and edge
  // rasterisation can disagree), every other pixel is byte-identical, and few pixels
  // differ at all.
  const Geometry box = makeGeometry(Box{{0.4, 0.3, 0.5}}, {0.8, 0.3, 0.2, 1.0});
  const Geometry ball = makeGeometry(Sphere{0.2}, {0.2, 0.5, 0.9, 1.0});
  const Geometry glass = makeGeometry(Sphere{0.3}, {0.1, 0.8, 0.3, 0.45});
  const Geometry plate = makeGeometry(Box{{0.6, 0.5, 0.04}}, {0.6, 0.6, 0.65, 1.0});
  const Geometry post = makeGeometry(Cylinder{0.1, 0.3}, {0.9, 0.6, 0.1, 1.0});
  std::vector<PlacedGeometry> scene{place(box, {0.3, -0.2, 0.4}), place(ball, {-0.6, 0.5, 0.5}),
                                    place(glass, {0.2, 0.9, 0.45})};
  for (int i = 0; i < 5; ++i) {  // resting on z = 0: their sides meet the ground at a depth tie
    scene.push_back(place(plate, {-1.0 + 0.5 * i, -1.0 + 0.3 * i, 0.02}));
    scene.push_back(place(post, {1.0 - 0.4 * i, -0.5 + 0.35 * i, 0.15}));
  }
  struct Case {
    Eigen::Vector3d eye, target;
    bool lighting;
    int supersampling;
    double cell, half_extent, z;
  };
  const Case cases[] = {
      {{2.5, -3.0, 1.8}, {0.0, 0.0, 0.5}, true, 1, 0.25, 4.0, 0.0},   // the default camera
      {{4.0, -4.5, 2.6}, {0.0, -0.8, 0.6}, false, 1, 0.25, 4.0, 0.0},  // the bench's, flat
      {{0.3, -0.4, 6.0}, {0.0, 0.0, 0.0}, true, 2, 0.25, 4.0, 0.0},   // from above
      {{5.0, 1.0, 0.15}, {0.0, 0.0, 0.1}, true, 1, 0.25, 4.0, 0.0},   // grazing, far cells tiny
      {{-1.5, 2.0, 0.6}, {1.0, -1.0, 0.0}, false, 3, 0.3, 2.0, 0.0},  // 13.3 cells, flat, x3
      {{3.0, 3.0, 1.2}, {0.0, 0.0, -0.1}, true, 3, 0.5, 3.0, -0.2},   // lower ground, x3
      {{1.0, -0.5, 0.4}, {-3.0, 2.0, 0.0}, true, 2, 0.1, 4.0, 0.0},   // 80 x 80 cells, near
  };
  std::size_t compared = 0;
  for (std::size_t c = 0; c < std::size(cases); ++c) {
    const Case& k = cases[c];
    RenderStyle style;
    style.lighting = k.lighting;
    style.supersampling = k.supersampling;
    style.ground_cell = k.cell;
    style.ground_half_extent = k.half_extent;
    style.ground_z = k.z;
    Camera camera;
    camera.p_WC = k.eye;
    camera.p_WT = k.target;
    camera.width = 320;
    camera.height = 240;
    Renderer textured(style), cells(style);
    cells.setTexturedGround(false);
    ASSERT_TRUE(textured.texturedGround());
    (void)textured.render(scene, camera);  // the second frame uses the probed texels
    const Image a = textured.render(scene, camera);
    const Image b = cells.render(scene, camera);
    ASSERT_EQ(a.rgb.size(), b.rgb.size());
    style.ground = false;
    Renderer bare(style);
    const Image none = bare.render(scene, camera);
    std::size_t differing = 0, far_differing = 0, ground = 0;
    for (int y = 0; y < a.height; ++y) {
      for (int x = 0; x < a.width; ++x) {
        const std::uint8_t *pa = a.pixel(x, y), *pb = b.pixel(x, y), *pn = none.pixel(x, y);
        ground += (pb[0] != pn[0] || pb[1] != pn[1] || pb[2] != pn[2]) ? 1 : 0;
        if (pa[0] == pb[0] && pa[1] == pb[1] && pa[2] == pb[2]) continue;
        ++differing;
        const double d = distanceToGroundLines(style, camera, x, y);
        if (d > 0.75) {
          ++far_differing;
          ADD_FAILURE() << "case " << c << ": pixel (" << x << ", " << y << ") differs " << d
                        << " px from the nearest cell edge: " << int{pa[0]} << " " << int{pa[1]} << " " << int{pa[2]}
                        << " against " << int{pb[0]} << " " << int{pb[1]} << " " << int{pb[2]};
          if (far_differing > 5) return;
        }
      }
    }
    const std::size_t pixels = static_cast<std::size_t>(a.width) * static_cast<std::size_t>(a.height);
    EXPECT_GT(ground, pixels / 8) << "case " << c << ": the ground should cover an eighth of the image";
    EXPECT_LE(differing, pixels / 1000) << "case " << c << ": more than 0.1 % of the pixels differ";
    compared += ground;
  }
  EXPECT_GT(compared, 100000U);

  // Images of one to six pixels (the probe needs two pixels: a 1 x 1 image draws the
  // cells), looking at the middle of an A cell (16, 16) and of a B cell (17, 16) through a
  // 0.5 deg field of view (a pixel ~2-4 cm of the 25 cm cell): the same property, pixel by
  // pixel, so every pixel the same.
  for (const auto& [w, h] : {std::pair{1, 1}, std::pair{2, 1}, std::pair{1, 2}, std::pair{3, 2}}) {
    for (const int variant : {0, 1, 2, 3}) {
      RenderStyle style;
      style.lighting = variant < 2;
      Camera camera;
      camera.p_WT = {variant % 2 == 0 ? 0.125 : 0.375, 0.125, 0.0};
      camera.fov_y_deg = 0.5;
      camera.width = w;
      camera.height = h;
      Renderer textured(style), cells(style);
      cells.setTexturedGround(false);
      (void)textured.render({}, camera);
      const Image a = textured.render({}, camera);
      const Image b = cells.render({}, camera);
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const std::uint8_t *pa = a.pixel(x, y), *pb = b.pixel(x, y);
          EXPECT_TRUE(pb[0] != 204 || pb[1] != 214) << "the background, not the ground";
          if (pa[0] != pb[0] || pa[1] != pb[1] || pa[2] != pb[2]) {
            EXPECT_LE(distanceToGroundLines(style, camera, x, y), 0.75)
                << w << "x" << h << " (" << x << ", " << y << ")";
          }
        }
      }
    }
  }
}

TEST(Renderer, LightingGivesVisibleFacesOfABoxDifferentShades) {
  RenderStyle style;
  style.ground = false;
  style.background = {1.0, 1.0, 1.0, 1.0};
  Renderer renderer(style);
  const Geometry box = makeGeometry(Box{{1.0, 1.0, 1.0}});
  Camera camera = frontCamera();
  camera.p_WC = {4.0, -3.0, 2.5};  // sees the +x, -y and +z faces
  const Image image = renderer.render({place(box)}, camera);

  // Face centres projected with a pinhole model written here (look-at basis by hand).
  const Eigen::Vector3d z_C = camera.p_WC.normalized();
  const Eigen::Vector3d x_C = Eigen::Vector3d::UnitZ().cross(z_C).normalized();
  const Eigen::Vector3d y_C = z_C.cross(x_C);
  auto shade = [&](const Eigen::Vector3d& p_W) {
    const Eigen::Vector3d d = p_W - camera.p_WC;
    const double depth = -d.dot(z_C);
    const int x = static_cast<int>(kCx + kF * d.dot(x_C) / depth);
    const int y = static_cast<int>(kCy - kF * d.dot(y_C) / depth);
    const std::uint8_t* p = image.pixel(x, y);
    // The box is red: lit red, ambient red, and a little white specular at most.
    EXPECT_GT(p[0], 2 * std::max(p[1], p[2])) << "pixel " << x << ", " << y;
    return static_cast<int>(p[0]);
  };
  const int px = shade({0.5, 0.0, 0.0}), py = shade({0.0, -0.5, 0.0}), pz = shade({0.0, 0.0, 0.5});
  // Ten levels (4 %) apart at least: the eye tells the faces apart.
  EXPECT_GT(std::abs(px - py), 10) << px << " " << py;
  EXPECT_GT(std::abs(py - pz), 10) << py << " " << pz;
  EXPECT_GT(std::abs(px - pz), 10) << px << " " << pz;
}

TEST(Renderer, GroundFillsTheLowerImageAndTheBackgroundTheUpper) {
  RenderStyle style = flatStyle();
  style.ground = true;
  Renderer renderer(style);
  const Image image = renderer.render({}, frontCamera(1.0));  // horizontal view from 1 m
  auto isGround = [&](const std::uint8_t* p) {
    for (const Rgba& c : {style.ground_rgba_a, style.ground_rgba_b}) {
      if (std::abs(p[0] - 255.0 * c[0]) <= 0.5 && std::abs(p[1] - 255.0 * c[1]) <= 0.5 &&
          std::abs(p[2] - 255.0 * c[2]) <= 0.5) {
        return true;
      }
    }
    return false;
  };
  // The bottom row looks 30 deg down: it meets z = 0 at 1/tan(30 deg) = 1.7 m, inside the 4 m ground.
  for (int x = 0; x < kWidth; x += 7) {
    EXPECT_TRUE(isGround(image.pixel(x, kHeight - 1))) << x;
    EXPECT_NEAR(image.pixel(x, 0)[0], 127.5, 0.5) << x;
  }
}

TEST(Renderer, TranslucentItemBlendsWithWhatIsBehind) {
  Renderer renderer(flatStyle());
  const Geometry back = makeGeometry(Box{{0.2, 2.0, 2.0}});
  const Geometry front = makeGeometry(Box{{0.2, 1.0, 1.0}}, {0.0, 0.0, 1.0, 0.5});
  const Image image = renderer.render({place(front, {1.0, 0, 0}), place(back)}, frontCamera());
  // Alpha 0.5 over opaque red: 0.5 * (0, 0, 255) + 0.5 * (255, 0, 0), rounded either way.
  const std::uint8_t* p = image.pixel(kWidth / 2, kHeight / 2);
  EXPECT_NEAR(p[0], 127.5, 1.0);
  EXPECT_EQ(p[1], 0);
  EXPECT_NEAR(p[2], 127.5, 1.0);
}

TEST(Renderer, CountsFramesAndTime) {
  Renderer renderer(flatStyle());
  const Geometry box = makeGeometry(Box{});
  for (int i = 0; i < 3; ++i) (void)renderer.render({place(box)}, frontCamera());
  EXPECT_EQ(renderer.stats().frames, 3);
  EXPECT_GT(renderer.stats().seconds, 0.0);
  EXPECT_GT(renderer.stats().fps(), 0.0);
  EXPECT_FALSE(renderer.glRenderer().empty());
  renderer.resetStats();
  EXPECT_EQ(renderer.stats().frames, 0);
}

std::string renderError(Renderer& renderer, const std::vector<PlacedGeometry>& scene, const Camera& camera) {
  try {
    (void)renderer.render(scene, camera);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no exception";
}

TEST(Renderer, BadInputGivesClearExceptions) {
  Renderer renderer(flatStyle());
  PlacedGeometry null_item;
  EXPECT_THROW((void)renderer.render({null_item}, frontCamera()), std::invalid_argument);
  EXPECT_NE(renderError(renderer, {null_item}, frontCamera()).find("scene item 0"), std::string::npos);

  const Geometry missing = makeGeometry(Mesh{"/nonexistent/part.stl", {1, 1, 1}});
  EXPECT_THROW((void)renderer.render({place(missing)}, frontCamera()), std::runtime_error);
  EXPECT_NE(renderError(renderer, {place(missing)}, frontCamera()).find("/nonexistent/part.stl"), std::string::npos);

  const Geometry flat = makeGeometry(Box{{1.0, 0.0, 1.0}});
  EXPECT_THROW((void)renderer.render({place(flat)}, frontCamera()), std::invalid_argument);

  Camera bad = frontCamera();
  bad.width = 0;
  EXPECT_THROW((void)renderer.render({}, bad), std::invalid_argument);
  bad = frontCamera();
  bad.p_WT = bad.p_WC;
  EXPECT_THROW((void)renderer.render({}, bad), std::invalid_argument);

  RenderStyle big = flatStyle();
  big.supersampling = 4;
  Renderer supersampled(big);
  Camera huge = frontCamera();
  huge.width = 5000;  // 20000 px wide supersampled: above OSMesa's 16384
  EXPECT_THROW((void)supersampled.render({}, huge), std::invalid_argument);

  RenderStyle wrong = flatStyle();
  wrong.supersampling = 5;
  EXPECT_THROW(Renderer{wrong}, std::invalid_argument);
  // The renderer still works after all of that.
  const Geometry box = makeGeometry(Box{});
  EXPECT_GT(findPixels(renderer.render({place(box)}, frontCamera()), isRed).count, 0);
}

TEST(Renderer, SceneBoundsComeFromShapesPosesAndMeshFiles) {
  MeshCache cache;
  const Geometry box = makeGeometry(Box{{1.0, 2.0, 3.0}});
  const Geometry cylinder = makeGeometry(Cylinder{0.5, 4.0});
  const Geometry tetra = makeGeometry(Mesh{std::string(FBSIM_TESTS_DIR) + "/data/tetrahedron.obj", {2, 1, 1}});
  PlacedGeometry rotated = place(cylinder, {10.0, 0.0, 0.0});
  rotated.X_WG.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::AlignedBox3d bounds =
      computeSceneBounds({place(box), rotated, place(tetra, {0.0, 0.0, -10.0})}, cache);
  // Box: [-0.5, 0.5] x [-1, 1] x [-1.5, 1.5]; the cylinder turned onto x spans x in
  // [8, 12]; the tetrahedron (x scaled by 2) spans z in [-10, -7].
  EXPECT_NEAR(bounds.min().x(), -0.5, 1e-9);
  EXPECT_NEAR(bounds.max().x(), 12.0, 1e-9);
  EXPECT_NEAR(bounds.min().y(), -1.0, 1e-9);
  EXPECT_NEAR(bounds.max().y(), 2.0, 1e-6);  // the tetrahedron reaches y = 2 (float file data)
  EXPECT_NEAR(bounds.min().z(), -10.0, 1e-9);
  EXPECT_NEAR(bounds.max().z(), 1.5, 1e-9);
}

TEST(RenderStyle, JsonRoundTripAndUnknownKeys) {
  RenderStyle s;
  s.ground_cell = 0.5;
  s.lighting = false;
  s.supersampling = 2;
  nlohmann::json j = s;
  const RenderStyle back = j.get<RenderStyle>();
  EXPECT_EQ(back.ground_cell, 0.5);
  EXPECT_FALSE(back.lighting);
  EXPECT_EQ(back.supersampling, 2);
  EXPECT_THROW((void)nlohmann::json({{"grund", true}}).get<RenderStyle>(), std::invalid_argument);
  EXPECT_THROW((void)nlohmann::json({{"background", {2.0, 0.0, 0.0, 1.0}}}).get<RenderStyle>(),
               std::invalid_argument);
  EXPECT_THROW((void)nlohmann::json({{"ground_cell", "big"}}).get<RenderStyle>(), std::invalid_argument);
}

}  // namespace
}  // namespace fbsim::engine
