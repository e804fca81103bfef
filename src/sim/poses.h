// The poses file of a run (OUT/poses.bin): every body's pose and every rotor's angle at a fixed
// rate, so that a replay (skyprune view: the web page and the glTF file) can be rebuilt from the run
// folder alone. docs/reference.md, "poses.bin", gives the format byte for byte.
//
// Layout: one text line "skyprune-poses 1\n", one line of JSON (the header: rate, frames, bodies,
// rotors, each with where its samples lie), padded with spaces so that the samples start at a
// multiple of 8 bytes, then the samples as little-endian float32. A body is a run of consecutive
// frames (a "track"): bodies that appear mid-run (the stump and the free piece at separation) start
// their track there, and the branch's segments end theirs. Frames follow common/frames.h (W, z up,
// metres); a pose maps the body's mesh files' frame to W.
#pragma once

#include "sim/pose_body.h"
#include "sim/simulation.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <unordered_map>
#include <vector>

namespace skyprune::physics {
class SawBody;
class Tree;
}  // namespace skyprune::physics

namespace skyprune::sim {

/// The format's version, the first line's number.
inline constexpr int kPosesFormatVersion = 1;
/// The default rate (output.poses_rate_hz).
inline constexpr double kDefaultPosesRate_hz = 50.0;

/// The blade i of a saw (its marks' mesh too, when it has one).
void addSawPoses(std::vector<PoseBody>& out, const SawConfig& saw, const physics::SawBody& body, int i);
/// A tree's fixed part, then its branch as Bullet has it: the held root and the segments (one when
/// rigid) before separation, the stump and the free piece after.
void addTreePoses(std::vector<PoseBody>& out, const physics::Tree& tree, int tree_index);

/// Records the poses of a simulation at output.poses_rate_hz (attach with every_ticks()) and writes
/// the file at the end. The rotors' angles are integrated every physics tick from the simulated
/// speeds, as the video's propellers are.
class PosesRecorder final : public Observer {
 public:
  /// run_dir: mesh paths inside it are written relative to it; those in the simulation's mesh
  /// folder as meshes/NAME, where the run folder holds them (the command line writes them there,
  /// Python's run(out_dir) copies them there).
  PosesRecorder(Simulation& sim, std::filesystem::path run_dir);
  void onSample(const Simulation& sim) override;
  /// The physics ticks between two frames.
  std::int64_t everyTicks() const { return every_ticks_; }
  /// The whole file's bytes.
  std::string bytes() const;
  /// Writes the file via a temporary name and a rename; throws std::runtime_error on I/O failure.
  void write(const std::filesystem::path& path) const;

 private:
  struct Track {
    std::string name, kind;
    int tree;
    std::vector<std::string> meshes;
    std::int64_t first_frame;
    std::vector<float> samples;  ///< 7 a frame: x, y, z, qx, qy, qz, qw
  };
  std::string meshName(const std::string& path) const;

  std::filesystem::path run_dir_, mesh_dir_;
  std::int64_t every_ticks_;
  double physics_rate_hz_;
  std::int64_t frames_ = 0;
  std::vector<Track> tracks_;
  std::unordered_map<std::string, std::size_t> open_;  ///< a body's name -> its last track
  std::vector<Eigen::Vector3d> hub_B_m_;
  std::vector<double> spin_;           ///< +1 counter-clockwise about +z_B, -1 clockwise
  std::vector<double> rotor_angle_rad_;  ///< integrated each physics tick
  std::vector<std::vector<float>> rotor_samples_;
  std::string propeller_mesh_;
};

}  // namespace skyprune::sim
