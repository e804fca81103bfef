// The checks of a mesh against what it stands for (assets/mesh_check.h), on small generated
// meshes: a cube, a cylinder, the shipped airframe scaled to millimetres.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "assets/mesh.h"
#include "assets/mesh_check.h"

using namespace skyprune::assets;

namespace {

/// A closed axis-aligned box, x and y centred on the origin, z from 0 to `h`.
MeshPart box(double w, double h, const std::string& name = "box") {
  MeshPart p;
  p.name = name;
  for (int k = 0; k < 8; ++k) {
    p.vertices_m.emplace_back((k & 1 ? 0.5 : -0.5) * w, (k & 2 ? 0.5 : -0.5) * w, k & 4 ? h : 0.0);
  }
  p.indices = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
               2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
  return p;
}

/// A closed cylinder of `n` sides about +z from 0 to `h`.
MeshPart cylinder(double d, double h, int n = 32) {
  MeshPart p;
  p.name = "branch";
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    p.vertices_m.emplace_back(0.5 * d * std::cos(a), 0.5 * d * std::sin(a), 0.0);
    p.vertices_m.emplace_back(0.5 * d * std::cos(a), 0.5 * d * std::sin(a), h);
  }
  const auto c0 = static_cast<unsigned>(p.vertices_m.size());
  p.vertices_m.emplace_back(0.0, 0.0, 0.0);
  p.vertices_m.emplace_back(0.0, 0.0, h);
  for (int i = 0; i < n; ++i) {
    const auto a = static_cast<unsigned>(2 * i), b = static_cast<unsigned>(2 * ((i + 1) % n));
    p.indices.insert(p.indices.end(), {a, b, a + 1, b, b + 1, a + 1, c0, b, a, c0 + 1, a + 1, b + 1});
  }
  return p;
}

BranchMeshSpec branch45() { return {0.045, 0.045, 0.5, 3.3}; }  // no taper: the model's 45 mm at the cut

AirframeMeshSpec pruner() {
  AirframeMeshSpec s;
  s.arm_length_m = 0.55;
  const double a = 0.55 / std::sqrt(2.0);
  s.rotor_hubs_m = {Eigen::Vector3d(a, -a, 0), Eigen::Vector3d(a, a, 0), Eigen::Vector3d(-a, a, 0),
                    Eigen::Vector3d(-a, -a, 0)};
  s.blade_centre_m = {0.625, 0.0, -0.12};
  s.contact_point_m = {0.70, 0.0, -0.12};
  s.blade_radius_m = 0.075;
  return s;
}

std::string airframeMesh() { return std::string(SKYPRUNE_SOURCE_DIR) + "/assets/meshes/airframe.obj"; }

}  // namespace

TEST(MeshCheckTest, AClosedBoxPassesTheGeometryChecks) {
  const MeshFindings f = checkMeshGeometry({box(1.0, 1.0)}, true);
  EXPECT_TRUE(f.ok());
  EXPECT_TRUE(f.warnings.empty());
}

TEST(MeshCheckTest, ANanVertexIsAnError) {
  MeshPart p = box(1.0, 1.0);
  p.vertices_m[4].x() = std::numeric_limits<double>::quiet_NaN();
  const MeshFindings f = checkMeshGeometry({p}, true);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.errors.front().find("not finite"), std::string::npos) << f.errors.front();
  p.vertices_m[4].x() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(checkMeshGeometry({p}, false).ok());
  EXPECT_FALSE(checkBranchMesh({p}, branch45(), "").ok());
}

TEST(MeshCheckTest, ZeroAreaTrianglesOnlyOrNoneAreDegenerate) {
  MeshPart flat = box(1.0, 1.0);
  for (Eigen::Vector3d& v : flat.vertices_m) v = Eigen::Vector3d(v.x(), 0.0, 0.0);  // all on a line
  const MeshFindings f = checkMeshGeometry({flat}, true);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.errors.front().find("degenerate"), std::string::npos) << f.errors.front();
  MeshPart none = box(1.0, 1.0);
  none.indices.clear();
  EXPECT_FALSE(checkMeshGeometry({none}, true).ok());
  MeshPart beyond = box(1.0, 1.0);
  beyond.indices[0] = 99;
  EXPECT_FALSE(checkMeshGeometry({beyond}, true).ok());
}

TEST(MeshCheckTest, AnOpenMeshWarns) {
  MeshPart p = box(1.0, 1.0);
  p.indices.resize(p.indices.size() - 6);  // one face off
  const MeshFindings f = checkMeshGeometry({p}, true);
  EXPECT_TRUE(f.ok());
  ASSERT_EQ(f.warnings.size(), 1u);
  EXPECT_NE(f.warnings.front().find("not closed"), std::string::npos) << f.warnings.front();
  EXPECT_TRUE(checkMeshGeometry({p}, false).warnings.empty()) << "video-only meshes may be open";
}

TEST(MeshCheckTest, TheSectionOfACylinderIsItsDiameter) {
  const auto d = sectionDiameter_m({cylinder(0.045, 1.0, 64)}, 0.5);
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(*d, 0.045, 0.045 * 0.01);
  EXPECT_FALSE(sectionDiameter_m({cylinder(0.045, 1.0)}, 1.5).has_value());
  EXPECT_TRUE(checkBranchMesh({cylinder(0.045, 1.0)}, branch45(), "").ok());
}

TEST(MeshCheckTest, AOneMetreCubeIsNotA45MillimetreBranch) {
  const MeshFindings f = checkBranchMesh({box(1.0, 1.0)}, branch45(), "set branch.mesh_scale: 0.001");
  ASSERT_FALSE(f.ok());
  const std::string& m = f.errors.front();
  EXPECT_NE(m.find("is 1 m"), std::string::npos) << m;
  EXPECT_NE(m.find("0.045 m"), std::string::npos) << m;
  EXPECT_NE(m.find("10 %"), std::string::npos) << m;
}

TEST(MeshCheckTest, ABranchBelowTheCutOrFarTooLongIsAnError) {
  const MeshFindings low = checkBranchMesh({cylinder(0.045, 0.3)}, branch45(), "");
  ASSERT_FALSE(low.ok());
  EXPECT_NE(low.errors.front().find("cut height"), std::string::npos) << low.errors.front();
  EXPECT_FALSE(checkBranchMesh({cylinder(0.045, 8.0)}, branch45(), "").ok());
  // the taper: a 40 mm section is the model's at the cut of a 45 mm branch tapering to 15 mm over 3.3 m
  EXPECT_NEAR(modelDiameterAtCut_m({0.045, 0.015, 0.5, 3.3}), 0.04045, 1e-5);
  EXPECT_TRUE(checkBranchMesh({cylinder(0.0405, 1.0)}, {0.045, 0.015, 0.5, 3.3}, "").ok());
}

TEST(MeshCheckTest, TheShippedAirframeMatchesThePrunerAndInMillimetresGetsTheHint) {
  const std::vector<MeshPart> parts = loadMeshFile(airframeMesh());
  const MeshFindings ok = checkAirframeMesh(parts, pruner(), "set robot.mesh_scale: 0.001");
  EXPECT_TRUE(ok.ok()) << (ok.errors.empty() ? "" : ok.errors.front());
  EXPECT_TRUE(ok.warnings.empty());
  const MeshFindings mm = checkAirframeMesh(scaledMesh(parts, 1000.0), pruner(), "set robot.mesh_scale: 0.001");
  ASSERT_FALSE(mm.ok());
  EXPECT_NE(mm.errors.front().find("m wide"), std::string::npos) << mm.errors.front();
  EXPECT_NE(mm.errors.front().find("millimetres? set robot.mesh_scale: 0.001"), std::string::npos) << mm.errors.front();
  EXPECT_TRUE(checkAirframeMesh(scaledMesh(scaledMesh(parts, 1000.0), 0.001), pruner(), "").ok());
}

TEST(MeshCheckTest, AnAirframeMustHaveItsRotorsWhereTheRobotFileHasThemAndHoldTheSaw) {
  std::vector<MeshPart> parts = loadMeshFile(airframeMesh());
  AirframeMeshSpec longer = pruner();
  longer.arm_length_m = 0.7;  // the robot file's rotors 0.7 m out, the mesh's at 0.55 m
  const double a = 0.7 / std::sqrt(2.0);
  longer.rotor_hubs_m = {Eigen::Vector3d(a, -a, 0), Eigen::Vector3d(a, a, 0), Eigen::Vector3d(-a, a, 0),
                         Eigen::Vector3d(-a, -a, 0)};
  const MeshFindings rotors = checkAirframeMesh(parts, longer, "");
  ASSERT_FALSE(rotors.ok());
  EXPECT_NE(rotors.errors.front().find("rotor1"), std::string::npos) << rotors.errors.front();
  AirframeMeshSpec far_saw = pruner();
  far_saw.blade_centre_m = {1.2, 0.0, -0.12};
  far_saw.contact_point_m = {1.275, 0.0, -0.12};
  const MeshFindings saw = checkAirframeMesh(parts, far_saw, "");
  ASSERT_FALSE(saw.ok());
  EXPECT_NE(saw.errors.front().find("saw"), std::string::npos) << saw.errors.front();
  // far wider than three rotor spans: no unit hint fits, still an error
  EXPECT_FALSE(checkAirframeMesh({box(4.0, 0.2)}, pruner(), "").ok());
}
