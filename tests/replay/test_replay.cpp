// The poses file of a run and what skyprune view makes of it: the poses against the telemetry's
// truth, bodies that appear at the separation, byte-identical reruns, the glTF file loaded back by
// tinygltf against the poses, and bad input.
#include "replay/replay.h"
#include "sim/config_io.h"
#include "sim/simulation.h"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>
#include <vector>

namespace skyprune {
namespace {

/// The folders this process made, removed when it ends.
struct TempDirs {
  std::vector<std::filesystem::path> dirs;
  ~TempDirs() {
    std::error_code ec;
    for (const auto& d : dirs) std::filesystem::remove_all(d, ec);
  }
};

std::filesystem::path freshDir(const std::string& name) {
  static TempDirs made;
  // One folder per process: ctest runs each test in its own process, several at once.
  const auto d = std::filesystem::temp_directory_path() /
                 ("skyprune_replay_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  made.dirs.push_back(d);
  return d;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// The paper cut, cut short two seconds after it snaps (4.7 s): every body kind, the pieces'
/// appearance and the first part of their fall.
const std::filesystem::path& paperCutRun() {
  static const std::filesystem::path dir = [] {
    const auto d = freshDir("paper_cut");
    const sim::Scenario s =
        sim::loadScenario(std::filesystem::path(SKYPRUNE_SOURCE_DIR) / "scenarios/paper_cut_45mm.yaml", {"duration_s=7.0"});
    sim::runScenario(s, {d, {}, {}, {}, {}});
    return d;
  }();
  return dir;
}

const replay::BodyTrack* track(const replay::Poses& p, const std::string& name) {
  for (const replay::BodyTrack& b : p.bodies) {
    if (b.name == name) return &b;
  }
  return nullptr;
}

TEST(Poses, AirframeMatchesTheTelemetrysTruthAtEveryFrame) {
  const replay::RunFolder run = replay::readRunFolder(paperCutRun());
  EXPECT_DOUBLE_EQ(run.poses.rate_hz, 50.0);
  // 7 s at 50 Hz, both ends: frames 0 .. 350.
  EXPECT_EQ(run.poses.frames, 351);
  const replay::BodyTrack* air = track(run.poses, "airframe");
  ASSERT_NE(air, nullptr);
  ASSERT_EQ(air->frames, run.poses.frames);
  const std::vector<double>& t = run.telemetry.at("t_s");
  const std::vector<double>& x = run.telemetry.at("x_m");
  const std::vector<double>& z = run.telemetry.at("z_m");
  // Telemetry at 100 Hz: row 2k is frame k (the same tick). Telemetry prints 7 significant
  // digits, the poses are float32 (2.4e-7 m at 2 m): 1e-5 m covers both.
  int compared = 0;
  for (long k = 0; k < air->frames && 2 * static_cast<std::size_t>(k) < t.size(); ++k) {
    const std::size_t row = 2 * static_cast<std::size_t>(k);
    ASSERT_NEAR(t[row], static_cast<double>(k) * run.poses.frame_dt_s, 1e-9);
    EXPECT_NEAR(air->position_W_m(k).x(), x[row], 1e-5) << "frame " << k;
    EXPECT_NEAR(air->position_W_m(k).z(), z[row], 1e-5) << "frame " << k;
    EXPECT_NEAR(air->quaternion_xyzw(k).norm(), 1.0, 1e-6);
    ++compared;
  }
  EXPECT_GT(compared, 300);
}

TEST(Poses, StumpAndPieceAppearAtTheSeparationAndTheBranchEnds) {
  const replay::RunFolder run = replay::readRunFolder(paperCutRun());
  const double sep_s = run.summary["cut"]["separation_time_s"].get<double>();
  const replay::BodyTrack* branch = track(run.poses, "tree0/segment0");
  const replay::BodyTrack* stump = track(run.poses, "tree0/stump");
  const replay::BodyTrack* piece = track(run.poses, "tree0/piece");
  ASSERT_NE(branch, nullptr);
  ASSERT_NE(stump, nullptr);
  ASSERT_NE(piece, nullptr);
  const double dt = run.poses.frame_dt_s;
  // The first frame at or after the separation's tick holds the pieces; the branch's last is before it.
  EXPECT_GE(static_cast<double>(piece->first_frame) * dt, sep_s - 1e-9);
  EXPECT_LT(static_cast<double>(piece->first_frame) * dt, sep_s + dt);
  EXPECT_EQ(stump->first_frame, piece->first_frame);
  EXPECT_EQ(branch->first_frame, 0);
  EXPECT_EQ(branch->first_frame + branch->frames, piece->first_frame);
  EXPECT_EQ(piece->first_frame + piece->frames, run.poses.frames);
  // The piece falls: 2.3 s after the separation it is lower than where it appeared (the branch
  // base is 2 m up; it lands on the ground).
  EXPECT_LT(piece->position_W_m(piece->frames - 1).z(), piece->position_W_m(0).z() - 1.0);
  // Static bodies hold still: the tree's fixed part at the identity, the stump where it was cut.
  const replay::BodyTrack* tree = track(run.poses, "tree0/static");
  ASSERT_NE(tree, nullptr);
  EXPECT_EQ(tree->position_W_m(tree->frames - 1), Eigen::Vector3d::Zero());
  EXPECT_EQ(stump->position_W_m(0), stump->position_W_m(stump->frames - 1));
  // Every rotor turns: its angle changes between frames, within (-pi, pi].
  ASSERT_EQ(run.poses.rotors.size(), 4u);
  for (const replay::RotorTrack& r : run.poses.rotors) {
    EXPECT_NE(r.angle_rad[100], r.angle_rad[101]) << r.name;
    for (float a : r.angle_rad) ASSERT_LE(std::abs(a), M_PI + 1e-6);
  }
}

TEST(Poses, BendingBranchHasItsSegmentsAndRerunsAreByteIdentical) {
  const auto a = freshDir("bending_a"), b = freshDir("bending_b");
  const sim::Scenario s = sim::loadScenario(std::filesystem::path(SKYPRUNE_SOURCE_DIR) / "scenarios/paper_cut_45mm.yaml",
                                            {"duration_s=5.5", "physics.branch_bending=true"});
  sim::runScenario(s, {a, {}, {}, {}, {}});
  sim::runScenario(s, {b, {}, {}, {}, {}});
  const std::string bytes = slurp(a / "poses.bin");
  EXPECT_EQ(bytes, slurp(b / "poses.bin"));
  const replay::Poses p = replay::readPoses(a / "poses.bin");
  int segments = 0;
  for (const replay::BodyTrack& t : p.bodies) segments += t.kind == "branch_segment";
  EXPECT_GE(segments, 2);
  EXPECT_NE(track(p, "tree0/branch_root"), nullptr);
  EXPECT_NE(track(p, "tree0/piece"), nullptr);
}

TEST(Poses, CorridorRunHasEveryTreeOfItsGeneratedCrown) {
  // clear_corridor flies a pruning job on a generated tree: its poses hold every branch's tree, as a
  // job's do (the mission passes the job's bodies on), not the airframe alone.
  const auto d = freshDir("corridor");
  const sim::Scenario s = sim::loadScenario(
      std::filesystem::path(SKYPRUNE_SOURCE_DIR) / "scenarios/corridor_small_tree.yaml", {"duration_s=5.0"});
  sim::runScenario(s, {d, {}, {}, {}, {}});
  const replay::Poses p = replay::readPoses(d / "poses.bin");
  std::set<int> trees;
  for (const replay::BodyTrack& t : p.bodies) {
    if (t.tree >= 0) trees.insert(t.tree);
  }
  EXPECT_EQ(trees.size(), static_cast<std::size_t>(s.tree.generator.branches))
      << "corridor_small_tree's generated branches, one job tree each";
  EXPECT_EQ(trees.size(), 24u);
  EXPECT_NE(track(p, "blade0"), nullptr);
}

TEST(Gltf, LoadsBackWithANodePerBodyTheRunsDurationAndItsPoses) {
  const replay::RunFolder run = replay::readRunFolder(paperCutRun());
  const auto glb = paperCutRun() / "replay.glb";
  replay::writeReplayGlb(run, glb);
  tinygltf::Model m;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&m, &err, &warn, glb.string())) << err;
  // The root (z up to y up), a node per body track, a propeller node per rotor.
  ASSERT_EQ(m.nodes.size(), 1 + run.poses.bodies.size() + run.poses.rotors.size());
  ASSERT_EQ(m.animations.size(), 1u);
  double end_s = 0.0;
  for (const tinygltf::AnimationSampler& s : m.animations[0].samplers) {
    end_s = std::max(end_s, m.accessors[static_cast<std::size_t>(s.input)].maxValues.at(0));
  }
  EXPECT_NEAR(end_s, run.summary["sim_time_s"].get<double>(), 1e-6);
  // The airframe's translation at frame 200 from the file against the poses.
  const replay::BodyTrack* air = track(run.poses, "airframe");
  int node = -1;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    if (m.nodes[i].name == "airframe") node = static_cast<int>(i);
  }
  ASSERT_GE(node, 0);
  bool found = false;
  for (const tinygltf::AnimationChannel& c : m.animations[0].channels) {
    if (c.target_node != node || c.target_path != "translation") continue;
    const tinygltf::Accessor& acc = m.accessors[static_cast<std::size_t>(m.animations[0].samplers[static_cast<std::size_t>(c.sampler)].output)];
    const tinygltf::BufferView& view = m.bufferViews[static_cast<std::size_t>(acc.bufferView)];
    ASSERT_EQ(acc.count, static_cast<std::size_t>(air->frames));
    float xyz[3];
    std::memcpy(xyz, m.buffers[0].data.data() + view.byteOffset + acc.byteOffset + 200 * 12, sizeof xyz);
    const Eigen::Vector3d want = air->position_W_m(200);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(xyz[k], want[k], 1e-6);
    found = true;
  }
  EXPECT_TRUE(found);
}

TEST(View, PageIsOneFileHoldingThreeAndTheRunsData) {
  const replay::RunFolder run = replay::readRunFolder(paperCutRun());
  const auto html = paperCutRun() / "replay.html";
  replay::writeReplayPage(run, html);
  const std::string page = slurp(html);
  EXPECT_NE(page.find("<script type=\"importmap\">"), std::string::npos);
  EXPECT_NE(page.find("\"skyprune-replay\""), std::string::npos);
  // Nothing to fetch: no http(s) URL in a src or href attribute, no module imported from a URL.
  EXPECT_EQ(page.find("src=\"http"), std::string::npos);
  EXPECT_EQ(page.find("href=\"http"), std::string::npos);
  EXPECT_EQ(page.find("from 'http"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(html.string() + ".tmp"));
  // Contact, separation (snapped) and the piece's strike are on the timeline.
  bool contact = false, snap = false;
  for (const replay::ReplayEvent& e : replay::replayEvents(run)) {
    contact = contact || e.kind == "contact";
    snap = snap || e.kind == "snap" || e.kind == "separation";
  }
  EXPECT_TRUE(contact);
  EXPECT_TRUE(snap);
}

TEST(View, BadInputNamesTheFile) {
  const auto dir = freshDir("bad");
  std::filesystem::create_directories(dir);
  EXPECT_THROW(replay::readRunFolder(dir / "missing"), replay::ReplayInputError);
  try {
    replay::readRunFolder(dir);
    FAIL() << "an empty folder is no run folder";
  } catch (const replay::ReplayInputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a run folder"), std::string::npos) << e.what();
  }
  // A run folder without its poses (a run from before them): named, with what to do.
  for (const char* f : {"summary.json", "telemetry.csv", "scenario.yaml"}) {
    std::filesystem::copy_file(paperCutRun() / f, dir / f);
  }
  try {
    replay::readRunFolder(dir);
    FAIL() << "no poses.bin";
  } catch (const replay::ReplayInputError& e) {
    EXPECT_NE(std::string(e.what()).find("poses.bin: no such file"), std::string::npos) << e.what();
  }
  // A truncated poses file.
  const std::string bytes = slurp(paperCutRun() / "poses.bin");
  std::ofstream(dir / "poses.bin", std::ios::binary) << bytes.substr(0, bytes.size() - 100);
  try {
    replay::readPoses(dir / "poses.bin");
    FAIL() << "a truncated poses.bin";
  } catch (const replay::ReplayInputError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "poses.bin", std::ios::binary) << "skyprune-poses 7\n{}\n";
  EXPECT_THROW(replay::readPoses(dir / "poses.bin"), replay::ReplayInputError);
}

}  // namespace
}  // namespace skyprune
