// Collision shapes from mesh parts (assets/mesh.h): one Bullet convex hull per part.
#pragma once

#include "assets/mesh.h"

#include <memory>
#include <vector>

class btCollisionShape;
class btCompoundShape;

namespace skyprune::physics {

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

CollisionShape makeConvexHullCompound(const std::vector<assets::MeshPart>& parts, double margin_m = kHullMargin_m);

}  // namespace skyprune::physics
