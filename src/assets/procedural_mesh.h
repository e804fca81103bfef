// Meshes made in code for the scene a scenario describes (trunk, limb, branch), written as OBJ
// files so that they load through the same assimp path as shipped assets, and the plane split that
// turns a cut branch into the two pieces that remain and fall.
#pragma once

#include "assets/mesh.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace skyprune::assets {

/// Closed frustum (tapered cylinder) from p0 (radius r0) to p1 (radius r1), `segments` sides.
MeshPart frustumMesh(const std::string& name, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double r0_m,
                     double r1_m, int segments = 16);

/// Writes parts as a Wavefront OBJ (one object per part), via a temporary file and a rename. What
/// the file reads as (objAsRead) goes into loadMeshFile's cache, so the writer's own later
/// loadMeshFile(path) does not read the file back.
void writeObj(const std::string& path, const std::vector<MeshPart>& parts, const std::string& header);

/// What loadMeshFile returns for the file writeObj writes from `parts`, computed without the file:
/// the vertices as printed (6 decimals) and parsed back by assimp's own number parser into floats,
/// one vertex per distinct position in the order the faces first use it (assimp's OBJ import and
/// its identical-vertex join), parts without triangles dropped. Empty when a part's name is one the
/// OBJ format would not carry unchanged (empty or with white space): read the file instead.
std::vector<MeshPart> objAsRead(const std::vector<MeshPart>& parts);

/// The two sides of a mesh cut by the plane through `point` with unit `normal`: triangles wholly on
/// one side go to it, triangles that straddle the plane are split along it. Each side is then capped
/// with the cut face, so both pieces are closed. `below` is the side opposite the normal.
struct SplitMesh {
  MeshPart below, above;
};
SplitMesh splitByPlane(const MeshPart& mesh, const Eigen::Vector3d& point, const Eigen::Vector3d& normal);

/// Volume (m^3) and centroid of a closed, consistently wound triangle mesh.
std::pair<double, Eigen::Vector3d> volumeAndCentroid(const MeshPart& mesh);

}  // namespace skyprune::assets
