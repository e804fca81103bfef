// loadMeshFile's per-process cache, and objAsRead: what a written OBJ reads back as, without the file.
#include "assets/mesh.h"
#include "assets/procedural_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

using namespace skyprune::assets;
namespace fs = std::filesystem;

fs::path tempDir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("skyprune_mesh_cache_" + tag + "_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

/// Bitwise equality (a -0 is not a +0): the cache must hand the physics exactly what assimp gives.
void expectSameBits(const std::vector<MeshPart>& a, const std::vector<MeshPart>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name) << what;
    ASSERT_EQ(a[i].vertices_m.size(), b[i].vertices_m.size()) << what << " part " << i;
    EXPECT_EQ(a[i].indices, b[i].indices) << what << " part " << i;
    for (std::size_t v = 0; v < a[i].vertices_m.size(); ++v) {
      EXPECT_EQ(0, std::memcmp(a[i].vertices_m[v].data(), b[i].vertices_m[v].data(), 3 * sizeof(double)))
          << what << " part " << i << " vertex " << v;
    }
  }
}

TEST(ObjAsReadTest, EqualsWhatAssimpReadsFromTheWrittenFile) {
  const fs::path dir = tempDir("asread");
  std::vector<std::vector<MeshPart>> cases;
  cases.push_back({frustumMesh("trunk", {1.8, 0.0, 0.0}, {1.8, 0.0, 3.5}, 0.15, 0.1, 20),
                   frustumMesh("limb", {1.0, 0.0, 1.95}, {1.8, 0.0, 1.95}, 0.05, 0.05, 16)});
  for (double d : {0.01, 0.045, 0.07}) {
    const MeshPart branch = frustumMesh("branch", Eigen::Vector3d::Zero(), {0.0, 0.0, 3.3}, d / 2, d / 6, 20);
    cases.push_back({branch});
    for (double h : {0.0, 0.1, 0.3000001, 1.7}) {
      for (const Eigen::Vector3d& n : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.17, -0.05, 1.0).normalized(),
                                       Eigen::Vector3d(-0.3, 0.2, 0.9).normalized()}) {
        const SplitMesh s = splitByPlane(branch, {0.001 * d, -0.0003, h}, n);
        cases.push_back({s.below});
        cases.push_back({s.above});
      }
    }
  }
  // Negative zeros, repeated and near-identical positions, a vertex no face uses.
  MeshPart odd;
  odd.name = "odd";
  odd.vertices_m = {{-0.0, 0.0, -0.0}, {0.0, 0.0, 0.0}, {1.0, 0.0, -0.0}, {1.0000004, 0.0, 0.0},
                    {0.0, 1.0, 0.0},   {5.0, 5.0, 5.0}, {-2.5e-7, 1.0, 0.0}, {0.1234565, -3.7777775, 12.3456785}};
  odd.indices = {0, 2, 4, 1, 3, 6, 2, 3, 7, 6, 4, 0};
  cases.push_back({odd});
  int n = 0;
  for (const auto& parts : cases) {
    const std::string path = (dir / ("m" + std::to_string(n++) + ".obj")).string();
    writeObj(path, parts, "test");
    expectSameBits(objAsRead(parts), importMeshFile(path), path);
    expectSameBits(loadMeshFile(path), importMeshFile(path), path + " (cached)");
  }
  fs::remove_all(dir);
}

TEST(MeshCacheTest, ARewrittenFileIsReadAgain) {
  const fs::path dir = tempDir("rewrite");
  const std::string path = (dir / "m.obj").string();
  writeObj(path, {frustumMesh("a", {0, 0, 0}, {0, 0, 1}, 0.1, 0.1, 8)}, "first");
  EXPECT_EQ(loadMeshFile(path).front().name, "a");
  {  // rewritten behind the cache's back, by another writer
    std::ofstream out(path, std::ios::trunc);
    out << "o other_name\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  }
  const std::vector<MeshPart> again = loadMeshFile(path);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again.front().name, "other_name");
  EXPECT_EQ(again.front().vertices_m.size(), 3u);
  fs::remove(path);
  EXPECT_THROW(loadMeshFile(path), AssetError);  // gone: its error, not the cached copy
  fs::remove_all(dir);
}

TEST(MeshCacheTest, AShippedMeshIsTheSameFromTheCache) {
  const std::string path = SKYPRUNE_SOURCE_DIR "/assets/meshes/airframe.obj";
  clearMeshCache();
  expectSameBits(loadMeshFile(path), importMeshFile(path), "first");
  expectSameBits(loadMeshFile(path), importMeshFile(path), "cached");
}

}  // namespace
