// Mesh loading through assimp: hand-written files with known vertices, the generated
// meshes in assets/meshes against their documented sizes, bad files, and the cache.

#include "engine/render/mesh_loader.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>

namespace fbsim::engine {
namespace {

const std::filesystem::path kData = std::filesystem::path(FBSIM_TESTS_DIR) / "data";
const std::filesystem::path kMeshes = std::filesystem::path(FBSIM_ASSETS_DIR) / "meshes";

// Float storage of exact small integers and of the hand normal (6, 3, 2) / 7: 1e-6 is
// a few float ulps at these magnitudes.
constexpr double kFloatTol = 1e-6;

std::string messageOf(const std::filesystem::path& path) {
  try {
    (void)loadMesh(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no exception";
}

// Face normals of the test tetrahedron (0,0,0), (1,0,0), (0,2,0), (0,0,3), worked out by
// hand: the three coordinate faces and the plane x + y/2 + z/3 = 1.
std::set<std::array<int, 3>> expectedTetraNormalsTimes7() { return {{0, 0, -7}, {0, -7, 0}, {-7, 0, 0}, {6, 3, 2}}; }

void expectTetrahedron(const TriangleMesh& mesh) {
  ASSERT_EQ(mesh.triangleCount(), 4U);
  ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
  EXPECT_NEAR(mesh.bounds.min().norm(), 0.0, kFloatTol);
  EXPECT_NEAR(mesh.bounds.max().x(), 1.0, kFloatTol);
  EXPECT_NEAR(mesh.bounds.max().y(), 2.0, kFloatTol);
  EXPECT_NEAR(mesh.bounds.max().z(), 3.0, kFloatTol);
  // Every dihedral angle of this tetrahedron is above the 30 deg crease limit, so each
  // vertex carries its face's normal; the set of those normals must be the hand set.
  std::set<std::array<int, 3>> normals;
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const float* n0 = &mesh.normals[9 * t];
    for (int k = 1; k < 3; ++k) {
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(mesh.normals[9 * t + 3 * k + c], n0[c], kFloatTol);
    }
    std::array<int, 3> rounded{};
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(7.0 * n0[c], std::round(7.0 * n0[c]), 1e-5);
      rounded[c] = static_cast<int>(std::lround(7.0 * n0[c]));
    }
    normals.insert(rounded);
  }
  EXPECT_EQ(normals, expectedTetraNormalsTimes7());
}

TEST(MeshLoader, LoadsObjWithOutwardFaceNormals) { expectTetrahedron(loadMesh(kData / "tetrahedron.obj")); }

TEST(MeshLoader, LoadsAsciiStlLikeTheSameObj) { expectTetrahedron(loadMesh(kData / "tetrahedron_ascii.stl")); }

TEST(MeshLoader, DaeAppliesNodeTransformAndUnitAndKeepsItsAxes) {
  // square_zup.dae: square [0,1]^2 mm at z = 0, node translation 500 mm, up_axis Z_UP.
  const TriangleMesh mesh = loadMesh(kData / "square_zup.dae");
  ASSERT_EQ(mesh.triangleCount(), 2U);
  EXPECT_NEAR(mesh.bounds.min().x(), 0.0, kFloatTol);
  EXPECT_NEAR(mesh.bounds.max().x(), 0.001, kFloatTol);
  EXPECT_NEAR(mesh.bounds.max().y(), 0.001, kFloatTol);
  EXPECT_NEAR(mesh.bounds.min().z(), 0.5, kFloatTol);  // not turned to y-up
  EXPECT_NEAR(mesh.bounds.max().z(), 0.5, kFloatTol);
  for (std::size_t i = 0; i < mesh.normals.size(); i += 3) EXPECT_NEAR(mesh.normals[i + 2], 1.0, kFloatTol);
}

// The generated meshes against the sizes docs/rendering.md and assets/meshes/README.md
// give: unit parts fill [-0.5, 0.5]^2 x [0, 1] and so on (min x, y, z; max x, y, z).
struct GeneratedMesh {
  const char* name;
  std::array<double, 6> bounds;
};

TEST(MeshLoader, GeneratedMeshesHaveTheDocumentedFramesInBothFormats) {
  // Base outline vertices at -50, 50, 70, 170, 190, 290 deg on the unit circle, the
  // platform's turned by 60 deg (10, 110, 130, 230, 250, 350 deg); extremes by hand:
  const double deg = std::numbers::pi / 180.0;
  const double c50 = std::cos(50.0 * deg);         // base max x; platform -min x (cos 130)
  const double base_min_x = std::cos(170.0 * deg);  // = cos 190; platform max x is cos 10 = -this
  const double base_max_y = std::sin(70.0 * deg);   // = sin 110; min y is sin 290 = sin 250 = -this
  const std::array<GeneratedMesh, 6> meshes{{
      {"stewart_base_plate", {base_min_x, -base_max_y, -1.0, c50, base_max_y, 0.0}},
      {"stewart_platform", {-c50, -base_max_y, 0.0, -base_min_x, base_max_y, 1.0}},
      {"stewart_leg_lower", {-0.5, -0.5, 0.0, 0.5, 0.5, 1.0}},
      {"stewart_leg_upper", {-0.5, -0.5, 0.0, 0.5, 0.5, 1.0}},
      {"ujoint_block", {-0.5, -0.5, -0.3, 0.5, 0.5, 0.3}},
      {"arm_link", {-0.05, -0.05, -0.05, 1.05, 0.05, 0.05}},
  }};
  for (const auto& m : meshes) {
    SCOPED_TRACE(m.name);
    const TriangleMesh stl = loadMesh(kMeshes / (std::string(m.name) + ".stl"));
    const TriangleMesh obj = loadMesh(kMeshes / (std::string(m.name) + ".obj"));
    EXPECT_EQ(stl.triangleCount(), obj.triangleCount());
    EXPECT_GT(stl.triangleCount(), 10U);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(stl.bounds.min()[i], m.bounds[i], kFloatTol);
      EXPECT_NEAR(stl.bounds.max()[i], m.bounds[3 + i], kFloatTol);
      EXPECT_NEAR(obj.bounds.min()[i], m.bounds[i], kFloatTol);
      EXPECT_NEAR(obj.bounds.max()[i], m.bounds[3 + i], kFloatTol);
    }
  }
}

TEST(MeshLoader, MissingFileNamesTheFile) {
  const std::string msg = messageOf(kData / "no_such_mesh.stl");
  EXPECT_NE(msg.find("no_such_mesh.stl"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not found"), std::string::npos) << msg;
}

TEST(MeshLoader, TruncatedBinaryStlThrowsNamingTheFile) {
  const std::string msg = messageOf(kData / "broken.stl");
  EXPECT_NE(msg.find("broken.stl"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot be parsed"), std::string::npos) << msg;
}

TEST(MeshLoader, MalformedDaeThrowsNamingTheFile) {
  const std::string msg = messageOf(kData / "garbage.dae");
  EXPECT_NE(msg.find("garbage.dae"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot be parsed"), std::string::npos) << msg;
}

TEST(MeshLoader, FileWithoutTrianglesThrows) {
  const std::string msg = messageOf(kData / "empty.obj");
  EXPECT_NE(msg.find("empty.obj"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no triangles"), std::string::npos) << msg;
}

TEST(MeshLoader, UnsupportedFormatIsRefusedEvenIfAssimpCouldReadIt) {
  EXPECT_FALSE(isSupportedMeshFile("a.ply"));
  EXPECT_TRUE(isSupportedMeshFile("a.STL"));
  EXPECT_TRUE(isSupportedMeshFile("dir/a.Dae"));
  const std::string msg = messageOf(kData / "tetrahedron.ply");
  EXPECT_NE(msg.find("tetrahedron.ply"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unsupported mesh format '.ply'"), std::string::npos) << msg;
}

TEST(MeshLoader, DirectoryIsNotAMesh) {
  const std::string msg = messageOf(kData);
  EXPECT_NE(msg.find("not a regular file"), std::string::npos) << msg;
}

TEST(MeshCache, LoadsEachFileOnceAndComparesNormalisedPaths) {
  MeshCache cache;
  const auto a = cache.get(kData / "tetrahedron.obj");
  const auto b = cache.get(kData / ".." / "data" / "tetrahedron.obj");
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(cache.loads(), 1U);
  const auto c = cache.get(kData / "tetrahedron_ascii.stl");
  EXPECT_NE(a.get(), c.get());
  EXPECT_EQ(cache.size(), 2U);
  EXPECT_EQ(cache.loads(), 2U);
}

TEST(MeshCache, FailedLoadThrowsEveryTimeAndIsNotCached) {
  MeshCache cache;
  EXPECT_THROW((void)cache.get(kData / "broken.stl"), std::runtime_error);
  EXPECT_THROW((void)cache.get(kData / "broken.stl"), std::runtime_error);
  EXPECT_EQ(cache.size(), 0U);
}

}  // namespace
}  // namespace fbsim::engine

// ---------------------------------------------------------------------------------------
// Hostile input (issue 13, item 4; docs/reliability.md, "Parsers"): sizes that used to
// hang assimp's post-processing are refused, or loaded in linear time, with a message
// naming the file and the limit.

namespace fbsim::engine {
namespace {

using fbsim::testing::TempDir;

void writeBinaryStl(const std::filesystem::path& path, std::uint32_t triangles,
                    const std::array<float, 9>& corners) {
  std::ofstream out(path, std::ios::binary);
  const std::string header(80, ' ');
  out.write(header.data(), 80);
  out.write(reinterpret_cast<const char*>(&triangles), 4);
  std::array<char, 50> record{};
  std::memcpy(record.data() + 12, corners.data(), 36);  // normal 0, then 3 corners, attribute 0
  for (std::uint32_t t = 0; t < triangles; ++t) out.write(record.data(), 50);
}

TEST(MeshLoaderLimits, FileLargerThanTheLimitIsRefusedBeforeAssimpReadsIt) {
  // The 4M-triangle binary STL (200 MB): refused on its size, without reading it.
  const TempDir tmp;
  const auto path = tmp.path() / "huge.stl";
  writeBinaryStl(path, 1, {0, 0, 0, 1, 0, 0, 0, 1, 0});
  {
    std::fstream out(path, std::ios::binary | std::ios::in | std::ios::out);
    const std::uint32_t count = 4000000;
    out.seekp(80);
    out.write(reinterpret_cast<const char*>(&count), 4);
  }
  std::filesystem::resize_file(path, 84 + 50ULL * 4000000);  // sparse: the records read as zeros
  const auto start = std::chrono::steady_clock::now();
  const std::string msg = messageOf(path);
  EXPECT_CONTAINS(msg, path.string());
  EXPECT_CONTAINS(msg, "200000084 bytes, more than the limit of 67108864 bytes");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
}

TEST(MeshLoaderLimits, TooManyTrianglesAfterTriangulationIsRefusedBeforePostProcessing) {
  // 4000 faces of 256 corners: a 4 MB OBJ that triangulates into 1,016,000 triangles.
  const TempDir tmp;
  const auto path = tmp.path() / "many.obj";
  {
    std::ofstream out(path);
    for (int k = 0; k < 256; ++k) {
      const double a = 2.0 * std::numbers::pi * k / 256;
      out << "v " << std::cos(a) << ' ' << std::sin(a) << " 0\n";
    }
    std::string face = "f";
    for (int k = 1; k <= 256; ++k) face += " " + std::to_string(k);
    for (int f = 0; f < 4000; ++f) out << face << '\n';
  }
  const std::string msg = messageOf(path);
  EXPECT_CONTAINS(msg, path.string());
  EXPECT_CONTAINS(msg, "has 1016000 triangles after import, more than the limit of 1000000");
}

TEST(MeshLoaderLimits, PolygonWithTooManyCornersIsRefused) {
  // Ear clipping is cubic in the corners: one 100k-corner face would hang.
  const TempDir tmp;
  const auto path = tmp.path() / "big_polygon.obj";
  {
    std::ofstream out(path);
    for (int k = 0; k < 300; ++k) out << "v " << std::cos(k * 0.02) << ' ' << std::sin(k * 0.02) << " 0\n";
    out << "f";
    for (int k = 1; k <= 300; ++k) out << ' ' << k;
    out << '\n';
  }
  const std::string msg = messageOf(path);
  EXPECT_CONTAINS(msg, path.string());
  EXPECT_CONTAINS(msg, "face 0 of mesh 0 has 300 corners, more than the limit of 256");
}

TEST(MeshLoaderLimits, HundredThousandCoincidentTrianglesLoadQuickly) {
  // Hung in aiProcess_GenSmoothNormals (every pair of coincident vertices compared). The
  // normals are now computed by the loader in linear time; a pile this large keeps the
  // face normals.
  const TempDir tmp;
  const auto path = tmp.path() / "pile.stl";
  writeBinaryStl(path, 100000, {0, 0, 0, 1, 0, 0, 0, 1, 0});
  const auto start = std::chrono::steady_clock::now();
  const TriangleMesh mesh = loadMesh(path);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
  ASSERT_EQ(mesh.triangleCount(), 100000U);
  for (std::size_t i = 0; i < mesh.normals.size(); i += 3) {
    ASSERT_NEAR(mesh.normals[i + 2], 1.0, kFloatTol) << i;  // the face normal, +z
  }
  // Degenerate triangles (three equal corners): no face normal anywhere, pointed up.
  writeBinaryStl(path, 100000, {1, 1, 1, 1, 1, 1, 1, 1, 1});
  const TriangleMesh dots = loadMesh(path);
  ASSERT_EQ(dots.triangleCount(), 100000U);
  EXPECT_NEAR(dots.normals[2], 1.0, kFloatTol);
}

TEST(MeshLoaderLimits, DeeplyNestedDaeIsRefused) {
  const TempDir tmp;
  const auto path = tmp.path() / "deep.dae";
  {
    std::ofstream out(path);
    out << "<?xml version=\"1.0\"?><COLLADA version=\"1.4.1\"><library_visual_scenes><visual_scene id=\"s\">";
    for (int i = 0; i < 100000; ++i) out << "<node>";
    for (int i = 0; i < 100000; ++i) out << "</node>";
    out << "</visual_scene></library_visual_scenes></COLLADA>";
  }
  const std::string msg = messageOf(path);
  EXPECT_CONTAINS(msg, path.string());
  EXPECT_CONTAINS(msg, "nested deeper than 256 levels");
}

TEST(MeshLoaderNormals, SmoothAcrossShallowEdgesCreasedAcrossSharpOnes) {
  // Two triangles folded by 10 deg along the y axis share smoothed normals on the shared
  // edge (the average of the two face normals); folded by 90 deg they keep their own.
  const TempDir tmp;
  for (const double fold_deg : {10.0, 90.0}) {
    const double a = fold_deg * std::numbers::pi / 180.0;
    const auto path = tmp.path() / "fold.obj";
    {
      std::ofstream out(path);
      out.precision(17);
      // Shared edge (0,0,0)-(0,1,0); one face in z = 0 towards -x, the other turned by `a`.
      out << "v 0 0 0\nv 0 1 0\nv -1 0 0\nv " << std::cos(a) << " 0 " << std::sin(a) << "\n";
      out << "f 1 2 3\nf 2 1 4\n";
    }
    const TriangleMesh mesh = loadMesh(path);
    ASSERT_EQ(mesh.triangleCount(), 2U);
    // Face normals: (0,0,1) for the first; the second is (0,0,1) turned by `a` about y...
    const Eigen::Vector3d n1(0, 0, 1), n2(-std::sin(a), 0, std::cos(a));
    const Eigen::Vector3d smooth = (n1 + n2).normalized();
    for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
      const Eigen::Vector3d p(mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]);
      const Eigen::Vector3d n(mesh.normals[3 * v], mesh.normals[3 * v + 1], mesh.normals[3 * v + 2]);
      const bool on_edge = std::abs(p.x()) < 1e-6 && std::abs(p.z()) < 1e-6;
      const Eigen::Vector3d own = v < 3 ? n1 : n2;
      const Eigen::Vector3d want = on_edge && fold_deg < 30.0 ? smooth : own;
      EXPECT_LT((n - want).norm(), 1e-5) << "fold " << fold_deg << " vertex " << v << " n " << n.transpose();
    }
  }
}

}  // namespace
}  // namespace fbsim::engine
