#include "physics/collision_shape.h"

#include <btBulletCollisionCommon.h>
#include <BulletCollision/CollisionShapes/btShapeHull.h>

namespace skyprune::physics {

CollisionShape::CollisionShape() = default;
CollisionShape::~CollisionShape() = default;
CollisionShape::CollisionShape(CollisionShape&&) noexcept = default;
CollisionShape& CollisionShape::operator=(CollisionShape&&) noexcept = default;

CollisionShape makeConvexHullCompound(const std::vector<assets::MeshPart>& parts, double margin_m) {
  CollisionShape shape;
  shape.compound = std::make_unique<btCompoundShape>();
  for (const assets::MeshPart& part : parts) {
    btConvexHullShape raw;
    for (const Eigen::Vector3d& v : part.vertices_m) raw.addPoint(btVector3(v.x(), v.y(), v.z()), false);
    // Zero margin while reducing: btShapeHull samples support points, and with Bullet's default
    // 4 cm margin every hull would come out 4 cm fatter than the mesh.
    raw.setMargin(0.0);
    raw.recalcLocalAabb();
    // Reduce to the hull's own vertices: fewer support points, same shape.
    btShapeHull reducer(&raw);
    reducer.buildHull(0.0);
    auto hull = std::make_unique<btConvexHullShape>();
    for (int i = 0; i < reducer.numVertices(); ++i) hull->addPoint(reducer.getVertexPointer()[i], false);
    hull->recalcLocalAabb();
    hull->setMargin(margin_m);
    btTransform identity;
    identity.setIdentity();
    shape.compound->addChildShape(identity, hull.get());
    shape.children.push_back(std::move(hull));
  }
  return shape;
}

}  // namespace skyprune::physics
