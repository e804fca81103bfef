// Mesh files (OBJ, STL, PLY, glTF, ... anything assimp reads) into triangle soups and into Bullet
// collision shapes. The same files feed the renderer later, so no geometry lives only in code.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

class btCollisionShape;
class btCompoundShape;

namespace skyprune::physics {

/// A missing or unreadable asset. The message names the file and why.
class AssetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One named part of a mesh file: vertices in the file's frame (metres), triangles as index triples.
struct MeshPart {
  std::string name;
  std::vector<Eigen::Vector3d> vertices_m;
  std::vector<unsigned> indices;
};

/// Loads every mesh of the file (node transforms applied). Throws AssetError.
std::vector<MeshPart> loadMeshFile(const std::string& path);

/// Axis-aligned bounds of all parts: {min, max}.
std::pair<Eigen::Vector3d, Eigen::Vector3d> meshBounds(const std::vector<MeshPart>& parts);
/// Axis-aligned bounds of one part's vertices (lo > hi when it has none).
std::pair<Eigen::Vector3d, Eigen::Vector3d> partBounds(const MeshPart& part);

/// Collision shape: one convex hull per part, gathered in a compound (a part per hull keeps concave
/// assemblies such as an airframe with arms honest). Children are owned by the returned holder.
struct CollisionShape {
  std::unique_ptr<btCompoundShape> compound;
  std::vector<std::unique_ptr<btCollisionShape>> children;
  CollisionShape();
  ~CollisionShape();
  CollisionShape(CollisionShape&&) noexcept;
  CollisionShape& operator=(CollisionShape&&) noexcept;
};
/// Collision margin of each hull (m): Bullet's contact skin, added outside the mesh surface.
constexpr double kHullMargin_m = 0.002;

CollisionShape makeConvexHullCompound(const std::vector<MeshPart>& parts, double margin_m = kHullMargin_m);

}  // namespace skyprune::physics
