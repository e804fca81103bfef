// A run folder read back for a replay (skyprune view): its poses file, summary, telemetry, the power
// line of its expanded scenario and the meshes its bodies name. Reads files only: no Bullet, no
// simulation.
#pragma once

#include "assets/mesh.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace skyprune::replay {

/// The folder is not a run folder, or a file of it is damaged: bad input (exit 2). The message
/// names the file and what was expected.
class ReplayInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One body's track of poses.bin: consecutive frames from first_frame on.
struct BodyTrack {
  std::string name, kind;
  int tree = -1;
  std::vector<std::string> meshes;  ///< as the file names them (relative: to the run folder)
  long first_frame = 0;
  long frames = 0;
  std::size_t offset = 0;           ///< bytes into the samples
  /// Frame first_frame + i: x, y, z (m, W), qx, qy, qz, qw (mesh frame -> W).
  Eigen::Vector3d position_W_m(long i) const;
  Eigen::Vector4d quaternion_xyzw(long i) const;
  std::vector<float> samples;       ///< 7 floats a frame
};

struct RotorTrack {
  std::string name;
  Eigen::Vector3d hub_B_m = Eigen::Vector3d::Zero();
  std::string spin;  ///< ccw | cw
  std::string mesh;  ///< the propeller's mesh, "" none
  long frames = 0;
  std::size_t offset = 0;
  std::vector<float> angle_rad;  ///< about +z_B at the hub, one a frame
};

/// poses.bin (sim/poses.h; docs/reference.md gives the layout).
struct Poses {
  double rate_hz = 0.0, frame_dt_s = 0.0;
  long frames = 0;
  std::vector<BodyTrack> bodies;
  std::vector<RotorTrack> rotors;
  std::string data;  ///< the samples, as in the file (little-endian float32)
};

/// Reads and checks a poses file. Throws ReplayInputError naming the file and what is wrong.
Poses readPoses(const std::filesystem::path& file);

/// A mesh a body names, as assimp reads it; `found` false when the file cannot be read (the replay
/// then draws a stand-in).
struct ReplayMesh {
  std::vector<assets::MeshPart> parts;
  bool found = false;
  std::string problem;  ///< why not, when not found
};

struct RunFolder {
  std::filesystem::path dir;
  Poses poses;
  nlohmann::ordered_json summary;
  std::vector<std::string> telemetry_columns;
  /// Every numeric column by name (text columns are left out: their codes are numeric).
  std::map<std::string, std::vector<double>> telemetry;
  std::vector<Eigen::Vector3d> power_line_W_m;  ///< empty: none
  double power_line_clearance_m = 0.0;
  std::map<std::string, ReplayMesh> meshes;     ///< by the name the poses file gives
};

/// Reads a run folder: poses.bin, summary.json, telemetry.csv and scenario.yaml are required.
/// Throws ReplayInputError (bad input) naming the file.
RunFolder readRunFolder(const std::filesystem::path& dir);

/// A mesh name of the poses file as a path (relative names are inside the run folder).
std::filesystem::path meshPath(const RunFolder& run, const std::string& name);

}  // namespace skyprune::replay
