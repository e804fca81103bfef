// Meshes checked at load, from the command line: a 1 m cube as the 45 mm branch, an airframe in
// millimetres (the hint, then mesh_scale), and nothing written on exit 2.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <cstdio>
#include <iterator>
#include <string>

#include <unistd.h>

#include "run_binary.h"

namespace fs = std::filesystem;

namespace {

fs::path scratchDir() {
  const fs::path dir = fs::temp_directory_path() / ("skyprune_mesh_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string scenario(const char* name) { return std::string(SKYPRUNE_SOURCE_DIR) + "/scenarios/" + name; }

/// A shipped mesh (assets/meshes/NAME.obj) with every vertex in millimetres.
fs::path millimetreCopy(const fs::path& dir, const std::string& name) {
  std::ifstream in(std::string(SKYPRUNE_SOURCE_DIR) + "/assets/meshes/" + name + ".obj");
  const fs::path path = dir / (name + "_mm.obj");
  std::ofstream out(path);
  std::string line;
  while (std::getline(in, line)) {
    double x = 0, y = 0, z = 0;
    if (std::sscanf(line.c_str(), "v %lf %lf %lf", &x, &y, &z) == 3) {
      out << "v " << x * 1000.0 << " " << y * 1000.0 << " " << z * 1000.0 << "\n";
    } else {
      out << line << "\n";
    }
  }
  return path;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST(MeshCheckCliTest, AOneMetreCubeAsTheBranchIsBadInputNamingBothDiameters) {
  const fs::path dir = scratchDir();
  const fs::path cube = dir / "cube.obj";
  std::ofstream(cube) << "o cube\n"
                         "v -0.5 -0.5 0\nv 0.5 -0.5 0\nv 0.5 0.5 0\nv -0.5 0.5 0\n"
                         "v -0.5 -0.5 1\nv 0.5 -0.5 1\nv 0.5 0.5 1\nv -0.5 0.5 1\n"
                         "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
                         "f 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
  const fs::path out = dir / "out_cube";
  const BinaryResult r = runSkyprune("run '" + scenario("paper_cut_45mm.yaml") + "' --no-progress --set branch.mesh='" +
                                     cube.string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("key 'branch.mesh'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("is 1 m"), std::string::npos) << r.out;                     // the mesh's
  EXPECT_NE(r.out.find("branch.diameter_m 0.045 m"), std::string::npos) << r.out;  // the model's
  EXPECT_FALSE(fs::exists(out)) << "nothing written on exit 2";
  fs::remove_all(dir);
}

TEST(MeshCheckCliTest, AMillimetreAirframeGetsTheHintAndFliesWithMeshScale) {
  const fs::path dir = scratchDir();
  const fs::path mm = millimetreCopy(dir, "airframe");
  const BinaryResult bad = runSkyprune("run '" + scenario("paper_cut_45mm.yaml") + "' --no-progress --set robot.mesh='" +
                                       mm.string() + "' --out '" + (dir / "out_mm").string() + "'");
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("key 'robot.mesh'"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("millimetres? set robot.mesh_scale: 0.001"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(dir / "out_mm"));
  // Scaled, it is the shipped airframe: the same run as with the shipped mesh, row for row.
  const std::string base = "run '" + scenario("paper_cut_45mm.yaml") + "' --no-progress";
  const BinaryResult shipped = runSkyprune(base + " --out '" + (dir / "out_m").string() + "'");
  const BinaryResult scaled = runSkyprune(base + " --set robot.mesh='" + mm.string() +
                                          "' --set robot.mesh_scale=0.001 --out '" + (dir / "out_scaled").string() + "'");
  ASSERT_EQ(shipped.code, 0) << shipped.out;
  ASSERT_EQ(scaled.code, 0) << scaled.out;
  EXPECT_EQ(readFile(dir / "out_m" / "telemetry.csv"), readFile(dir / "out_scaled" / "telemetry.csv"));
  EXPECT_TRUE(fs::exists(dir / "out_scaled" / "meshes" / "airframe_scaled.obj"));
  fs::remove_all(dir);
}

TEST(MeshCheckCliTest, MillimetreBladeMeshesGetTheHintAndCutAsTheShippedOnesWithTheirScale) {
  const fs::path dir = scratchDir();
  const fs::path blade = millimetreCopy(dir, "saw_blade");
  const fs::path marks = millimetreCopy(dir, "saw_blade_marks");
  const std::string base = "run '" + scenario("paper_cut_45mm.yaml") + "' --no-progress";
  const std::string mm = " --set robot.saw.blade_mesh='" + blade.string() + "' --set robot.saw.blade_marks_mesh='" +
                         marks.string() + "'";
  const BinaryResult bad = runSkyprune(base + mm + " --out '" + (dir / "out_mm").string() + "'");
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("key 'robot.saw.blade_mesh'"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("millimetres? set robot.saw.blade_mesh_scale: 0.001"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(dir / "out_mm"));
  // Scaled, both are the shipped meshes: the blade's collision hull, and so the cut, row for row.
  const BinaryResult shipped = runSkyprune(base + " --out '" + (dir / "out_m").string() + "'");
  const BinaryResult scaled =
      runSkyprune(base + mm + " --set robot.saw.blade_mesh_scale=0.001 --out '" + (dir / "out_scaled").string() + "'");
  ASSERT_EQ(shipped.code, 0) << shipped.out;
  ASSERT_EQ(scaled.code, 0) << scaled.out;
  EXPECT_EQ(readFile(dir / "out_m" / "telemetry.csv"), readFile(dir / "out_scaled" / "telemetry.csv"));
  EXPECT_TRUE(fs::exists(dir / "out_scaled" / "meshes" / "blade_scaled.obj"));
  EXPECT_TRUE(fs::exists(dir / "out_scaled" / "meshes" / "blade_marks_scaled.obj"));
  fs::remove_all(dir);
}

TEST(MeshCheckCliTest, AMillimetrePropellerGetsTheHintAndIsDrawnWithItsScale) {
  const fs::path dir = scratchDir();
  const fs::path prop = millimetreCopy(dir, "propeller");
  const std::string base = "run '" + scenario("paper_step.yaml") + "' --no-progress --set duration_s=0.1 --set "
                           "robot.propeller_mesh='" + prop.string() + "'";
  const BinaryResult bad = runSkyprune(base + " --out '" + (dir / "out_mm").string() + "'");
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("key 'robot.propeller_mesh'"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("millimetres? set robot.propeller_mesh_scale: 0.001"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(dir / "out_mm"));
  // Scaled, it flies and is drawn from the scaled copy (a short video renders).
  const BinaryResult scaled = runSkyprune(base + " --set robot.propeller_mesh_scale=0.001 --video --size 320x180 --out '" +
                                          (dir / "out_scaled").string() + "'");
  ASSERT_EQ(scaled.code, 0) << scaled.out;
  EXPECT_TRUE(fs::exists(dir / "out_scaled" / "meshes" / "propeller_scaled.obj"));
  EXPECT_GT(fs::file_size(dir / "out_scaled" / "video.mp4"), 1000u);
  fs::remove_all(dir);
}
