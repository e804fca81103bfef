#include "sim/poses.h"

#include "assets/mesh.h"
#include "common/rotor_spec.h"
#include "physics/saw_body.h"
#include "physics/tree.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace skyprune::sim {

static_assert(std::endian::native == std::endian::little, "poses.bin is written little-endian by memcpy");

void addSawPoses(std::vector<PoseBody>& out, const SawConfig& saw, const physics::SawBody& body, int i) {
  PoseBody b{"blade" + std::to_string(i), "blade", -1, {saw.blade_mesh}, body.pose_W()};
  if (!saw.blade_marks_mesh.empty()) b.meshes.push_back(saw.blade_marks_mesh);
  out.push_back(std::move(b));
}

void addTreePoses(std::vector<PoseBody>& out, const physics::Tree& tree, int tree_index) {
  const std::string prefix = "tree" + std::to_string(tree_index) + "/";
  out.push_back({prefix + "static", "tree", tree_index, {tree.staticMeshPath()}, Eigen::Isometry3d::Identity()});
  int segment = 0;
  for (const physics::BranchPiece& piece : tree.pieces()) {
    // pieces(): "branch_root" and the segments ("branch", base to tip) before the separation,
    // "stump" and "free" after it.
    if (piece.name == "branch") {
      out.push_back({prefix + "segment" + std::to_string(segment++), "branch_segment", tree_index, {piece.mesh_path},
                     piece.mesh_pose_W});
    } else if (piece.name == "free") {
      out.push_back({prefix + "piece", "piece", tree_index, {piece.mesh_path}, piece.mesh_pose_W});
    } else {
      out.push_back({prefix + piece.name, piece.name == "stump" ? "stump" : "branch_root", tree_index,
                     {piece.mesh_path}, piece.mesh_pose_W});
    }
  }
}

PosesRecorder::PosesRecorder(Simulation& sim, std::filesystem::path run_dir)
    : run_dir_(std::filesystem::absolute(run_dir).lexically_normal()),
      every_ticks_(std::max<std::int64_t>(
          1, std::llround(sim.scenario().physics.rate_hz / sim.scenario().output.poses_rate_hz))),
      physics_rate_hz_(sim.scenario().physics.rate_hz),
      hub_B_m_(rotorPositions_B(sim.scenario().robot.rotors.rotors())) {
  const Scenario& sc = sim.scenario();
  if (!sim.meshDir().empty()) mesh_dir_ = std::filesystem::absolute(sim.meshDir()).lexically_normal();
  for (const RotorSpec& r : sc.robot.rotors.rotors()) spin_.push_back(r.spinSign());
  // A propeller turns about the centre of the airframe's disc part of its rotor ("rotor1".."rotorN"),
  // where the video draws it.
  for (const assets::MeshPart& part : assets::loadMeshFile(sim.airframeMeshPath())) {
    for (std::size_t i = 0; i < hub_B_m_.size(); ++i) {
      if (part.name != "rotor" + std::to_string(i + 1) || part.vertices_m.empty()) continue;
      const auto [lo, hi] = assets::partBounds(part);
      hub_B_m_[i] = 0.5 * (lo + hi);
    }
  }
  rotor_angle_rad_.assign(spin_.size(), 0.0);
  rotor_samples_.resize(spin_.size());
  propeller_mesh_ = sim.scenario().robot.propeller_mesh;
  sim.onIntegrated([this](const Simulation& s) {
    const RotorVector w_radps = s.rotorSpeeds_radps();
    for (std::size_t i = 0; i < rotor_angle_rad_.size(); ++i) {
      // Kept in [-pi, pi] by whole turns (std::remainder each tick was half the file's cost).
      double a = rotor_angle_rad_[i] + spin_[i] * w_radps[static_cast<Eigen::Index>(i)] * s.dt_s();
      while (a > M_PI) a -= 2.0 * M_PI;
      while (a < -M_PI) a += 2.0 * M_PI;
      rotor_angle_rad_[i] = a;
    }
  });
}

void PosesRecorder::onSample(const Simulation& sim) {
  if (sim.state().tick % every_ticks_ != 0) return;
  const std::int64_t frame = sim.state().tick / every_ticks_;
  if (frame < frames_) return;  // this frame is recorded already (finish() after the last tick)
  for (const PoseBody& b : sim.poseBodies()) {
    // The body's open track (it had a sample in the last frame), or a new one: a body that appears
    // now, or comes back after a gap.
    const auto it = open_.find(b.name);
    Track* track = nullptr;
    if (it != open_.end()) {
      Track& t = tracks_[it->second];
      if (t.first_frame + static_cast<std::int64_t>(t.samples.size() / 7) == frame) track = &t;
    }
    if (track == nullptr) {
      std::vector<std::string> meshes;
      for (const std::string& m : b.meshes) meshes.push_back(meshName(m));
      tracks_.push_back({b.name, b.kind, b.tree, std::move(meshes), frame, {}});
      open_[b.name] = tracks_.size() - 1;
      track = &tracks_.back();
    }
    const Eigen::Vector3d p = b.pose_W.translation();
    const Eigen::Quaterniond q(b.pose_W.rotation());
    for (double v : {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()}) track->samples.push_back(static_cast<float>(v));
  }
  for (std::size_t i = 0; i < rotor_samples_.size(); ++i) {
    rotor_samples_[i].push_back(static_cast<float>(rotor_angle_rad_[i]));
  }
  frames_ = frame + 1;
}

std::string PosesRecorder::meshName(const std::string& path) const {
  // Inside the run folder (the generated tree, branch and pieces): relative to it, so that the
  // folder can move; elsewhere (the robot's meshes) as the expanded scenario names it.
  std::error_code ec;
  const std::filesystem::path abs = std::filesystem::absolute(path, ec).lexically_normal();
  if (!mesh_dir_.empty()) {
    const std::filesystem::path in_meshes = abs.lexically_relative(mesh_dir_);
    if (!in_meshes.empty() && *in_meshes.begin() != "..") return (std::filesystem::path("meshes") / in_meshes).generic_string();
  }
  const std::filesystem::path rel = abs.lexically_relative(run_dir_);
  if (!run_dir_.empty() && !rel.empty() && *rel.begin() != "..") return rel.generic_string();
  return ec ? path : abs.generic_string();
}

std::string PosesRecorder::bytes() const {
  nlohmann::ordered_json header;
  header["format"] = "skyprune-poses";
  header["version"] = kPosesFormatVersion;
  header["rate_hz"] = physics_rate_hz_ / static_cast<double>(every_ticks_);
  header["frame_dt_s"] = static_cast<double>(every_ticks_) / physics_rate_hz_;
  header["frames"] = frames_;
  header["pose"] = {"x_m", "y_m", "z_m", "qx", "qy", "qz", "qw"};
  std::size_t offset = 0;
  nlohmann::ordered_json bodies = nlohmann::ordered_json::array();
  for (const Track& t : tracks_) {
    const std::size_t n = t.samples.size() / 7;
    bodies.push_back({{"name", t.name}, {"kind", t.kind}, {"tree", t.tree}, {"meshes", t.meshes},
                      {"first_frame", t.first_frame}, {"frames", n}, {"offset", offset}});
    offset += t.samples.size() * sizeof(float);
  }
  header["bodies"] = std::move(bodies);
  nlohmann::ordered_json rotors = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < rotor_samples_.size(); ++i) {
    const Eigen::Vector3d& h = hub_B_m_[i];
    rotors.push_back({{"name", "rotor" + std::to_string(i + 1)},
                      {"hub_B_m", {h.x(), h.y(), h.z()}},
                      {"spin", spin_[i] > 0 ? "ccw" : "cw"},
                      {"mesh", propeller_mesh_.empty() ? nlohmann::ordered_json(nullptr)
                                                       : nlohmann::ordered_json(meshName(propeller_mesh_))},
                      {"first_frame", 0},
                      {"frames", rotor_samples_[i].size()},
                      {"offset", offset}});
    offset += rotor_samples_[i].size() * sizeof(float);
  }
  header["rotors"] = std::move(rotors);
  header["data_bytes"] = offset;

  std::string out = "skyprune-poses " + std::to_string(kPosesFormatVersion) + "\n" + header.dump();
  // The samples start at a multiple of 8 bytes (a Float32Array over the file needs 4).
  while ((out.size() + 1) % 8 != 0) out += ' ';
  out += '\n';
  const std::size_t data_start = out.size();
  out.resize(data_start + offset);
  char* p = out.data() + data_start;
  for (const Track& t : tracks_) {
    std::memcpy(p, t.samples.data(), t.samples.size() * sizeof(float));
    p += t.samples.size() * sizeof(float);
  }
  for (const std::vector<float>& r : rotor_samples_) {
    std::memcpy(p, r.data(), r.size() * sizeof(float));
    p += r.size() * sizeof(float);
  }
  return out;
}

void PosesRecorder::write(const std::filesystem::path& path) const { writeFileAtomic(path, bytes()); }

}  // namespace skyprune::sim
