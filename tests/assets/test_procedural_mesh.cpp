// Generated meshes and the plane split of a cut branch.
#include "assets/procedural_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

using namespace skyprune::assets;

namespace {
// A 32-sided frustum's volume is that of the inscribed polygon prism: within 1 % of the circle's.
constexpr double kPolygonVolumeTol = 0.01;
}  // namespace

TEST(ProceduralMeshTest, FrustumIsClosedOutwardAndHasTheFrustumVolume) {
  const MeshPart m = frustumMesh("f", {0, 0, 0}, {0, 0, 2.0}, 0.05, 0.02, 32);
  const auto [volume, centroid] = volumeAndCentroid(m);
  const double exact = M_PI * 2.0 / 3.0 * (0.05 * 0.05 + 0.05 * 0.02 + 0.02 * 0.02);
  EXPECT_NEAR(volume, exact, kPolygonVolumeTol * exact);  // positive: wound outwards
  EXPECT_NEAR(centroid.x(), 0.0, 1e-12);
  EXPECT_LT(centroid.z(), 1.0);  // wider at the base
}

TEST(ProceduralMeshTest, SplitPiecesAreClosedAndAddUpToTheWhole) {
  const MeshPart m = frustumMesh("branch", {0, 0, 0}, {0.3, 0, 3.0}, 0.0225, 0.0075, 24);
  const double whole = volumeAndCentroid(m).first;
  for (double h : {0.2, 0.5, 1.7}) {
    SCOPED_TRACE(h);
    const SplitMesh s = splitByPlane(m, {0, 0, h}, {0, 0, 1});
    const double below = volumeAndCentroid(s.below).first, above = volumeAndCentroid(s.above).first;
    EXPECT_GT(below, 0.0);
    EXPECT_GT(above, 0.0);
    EXPECT_NEAR(below + above, whole, 1e-9 * whole + 1e-12);  // capped: nothing lost, nothing added
    for (const auto& v : s.below.vertices_m) EXPECT_LE(v.z(), h + 1e-12);
    for (const auto& v : s.above.vertices_m) EXPECT_GE(v.z(), h - 1e-12);
  }
}

TEST(ProceduralMeshTest, WrittenObjReadsBackThroughAssimp) {
  const auto dir = std::filesystem::temp_directory_path() / "skyprune_test_procedural";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "f.obj").string();
  const MeshPart m = frustumMesh("limb", {0, 0, 0}, {1, 0, 0}, 0.05, 0.05, 12);
  writeObj(path, {m}, "test");
  const auto parts = loadMeshFile(path);
  ASSERT_EQ(parts.size(), 1u);
  EXPECT_EQ(parts[0].indices.size(), m.indices.size());
  const auto [lo, hi] = meshBounds(parts);
  EXPECT_NEAR(hi.x() - lo.x(), 1.0, 1e-6);
  std::filesystem::remove_all(dir);
}
