// Scenario files: parsing, validation errors (file, line, key, expectation), overrides, expansion.
#include "sim/config_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

using skyprune::sim::ConfigError;
using skyprune::sim::ControllerType;
using skyprune::sim::emitScenario;
using skyprune::sim::loadScenario;
using skyprune::sim::parseScenario;
using skyprune::sim::Scenario;

namespace {

const std::filesystem::path kRoot = SKYPRUNE_SOURCE_DIR;
const std::string kRobotLine = "robot: " + (kRoot / "assets/robots/pruner.yaml").string() + "\n";

Scenario parse(const std::string& body, const std::vector<std::string>& sets = {}) {
  return parseScenario(kRobotLine + body, "inline.yaml", kRoot / "scenarios", sets);
}

/// Returns the ConfigError message of parsing `body`, or "" when it parses.
std::string errorOf(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    parseScenario(text, "inline.yaml", kRoot / "scenarios", sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ScenarioConfigTest, DefaultsComeFromTheRobotFileAndModel) {
  const Scenario s = parse("name: t\n");
  EXPECT_EQ(s.name, "t");
  EXPECT_DOUBLE_EQ(s.robot.mass_kg, 9.0);
  EXPECT_DOUBLE_EQ(s.robot.inertia_kgm2.y(), 0.80);
  EXPECT_DOUBLE_EQ(s.robot.rotors.shared.k_f, 1.35e-4);
  EXPECT_DOUBLE_EQ(s.physics.rate_hz, 1000.0);
  EXPECT_EQ(s.controller.type, ControllerType::Nftsm);
  EXPECT_TRUE(std::filesystem::exists(s.robot.mesh)) << s.robot.mesh;
}

TEST(ScenarioConfigTest, UnknownKeyNamesFileLineKeyAndTheKnownKeys) {
  const std::string msg = errorOf(kRobotLine + "name: t\ncontroller:\n  type: nftsm\n  rate_hx: 500\n");
  EXPECT_NE(msg.find("inline.yaml:5:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("controller.rate_hx"), std::string::npos) << msg;
  EXPECT_NE(msg.find("rate_hz"), std::string::npos) << msg;  // lists what was expected
}

TEST(ScenarioConfigTest, WrongTypeAndOutOfRangeSayWhatWasExpected) {
  std::string msg = errorOf(kRobotLine + "duration_s: ten\n");
  EXPECT_NE(msg.find("inline.yaml:2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("duration_s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected a number"), std::string::npos) << msg;

  msg = errorOf(kRobotLine + "branch:\n  diameter_m: -0.02\n");
  EXPECT_NE(msg.find("inline.yaml:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("branch.diameter_m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(0.0, 0.3]"), std::string::npos) << msg;

  msg = errorOf(kRobotLine + "controller:\n  type: lqr\n");
  EXPECT_NE(msg.find("controller.type"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nftsm mpc pid"), std::string::npos) << msg;

  msg = errorOf(kRobotLine + "robot_mass: 3\n");
  EXPECT_NE(msg.find("unknown key 'robot_mass'"), std::string::npos) << msg;
}

TEST(ScenarioConfigTest, VectorsNeedThreeNumbers) {
  const std::string msg = errorOf(kRobotLine + "initial:\n  position_m: [0, 1]\n");
  EXPECT_NE(msg.find("initial.position_m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("3 numbers"), std::string::npos) << msg;
}

TEST(ScenarioConfigTest, ListItemsAreValidatedWithTheirIndex) {
  const std::string msg =
      errorOf(kRobotLine + "disturbance:\n  torque_steps:\n    - {start_s: 1.0, torque_Nm: [1, 0, 0]}\n"
                           "    - {start_s: 2.0, torq_Nm: [1, 0, 0]}\n");
  EXPECT_NE(msg.find("disturbance.torque_steps[1].torq_Nm"), std::string::npos) << msg;
  EXPECT_NE(msg.find("inline.yaml:5"), std::string::npos) << msg;
}

TEST(ScenarioConfigTest, MissingRobotAndMissingFilesAreErrors) {
  EXPECT_NE(errorOf("name: t\n").find("key 'robot': required"), std::string::npos);
  const std::string msg = errorOf("robot: no_such_robot.yaml\n");
  EXPECT_NE(msg.find("no_such_robot.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not found"), std::string::npos) << msg;
  EXPECT_THROW(loadScenario(kRoot / "scenarios/does_not_exist.yaml"), ConfigError);
}

TEST(ScenarioConfigTest, SyntaxErrorGivesTheLine) {
  const std::string msg = errorOf(kRobotLine + "name: t\ncontroller: {type: nftsm\n");
  EXPECT_NE(msg.find("inline.yaml:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("YAML syntax error"), std::string::npos) << msg;
}

TEST(ScenarioConfigTest, CrossFieldChecks) {
  // The control rate must divide the physics rate.
  std::string msg = errorOf(kRobotLine + "controller:\n  rate_hz: 300\n");
  EXPECT_NE(msg.find("integer divisor"), std::string::npos) << msg;
  // A robot too heavy for its rotors.
  msg = errorOf(kRobotLine + "plant: {mass_scale: 1.2}\n");
  EXPECT_EQ(msg, "");  // the plant may be heavier than the robot file, within what the rotors lift
  msg = errorOf("robot:\n  file: " + (kRoot / "assets/robots/pruner.yaml").string() + "\n  mass_kg: 30\n");
  EXPECT_NE(msg.find("cannot lift"), std::string::npos) << msg;
}

TEST(ScenarioConfigTest, RobotOverridesInTheScenarioOverlayTheFile) {
  const Scenario s = parseScenario("robot:\n  file: " + (kRoot / "assets/robots/pruner.yaml").string() +
                                       "\n  mass_kg: 8.5\n  rotors: {time_constant_s: 0.03}\n",
                                   "inline.yaml", kRoot, {});
  EXPECT_DOUBLE_EQ(s.robot.mass_kg, 8.5);
  EXPECT_DOUBLE_EQ(s.robot.rotors.shared.time_constant_s, 0.03);
  EXPECT_DOUBLE_EQ(s.robot.rotors.shared.k_f, 1.35e-4);  // untouched keys keep the file's values
}

TEST(ScenarioConfigTest, SetOverridesUseTheSameValidation) {
  Scenario s = parse("name: t\n", {"branch.diameter_m=0.03", "controller.type=mpc", "robot.mass_kg=8"});
  EXPECT_DOUBLE_EQ(s.branch.diameter_m, 0.03);
  EXPECT_EQ(s.controller.type, ControllerType::Mpc);
  EXPECT_DOUBLE_EQ(s.robot.mass_kg, 8.0);

  std::string msg = errorOf(kRobotLine, {"branch.diameter_m=abc"});
  EXPECT_NE(msg.find("--set branch.diameter_m=abc"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected a number"), std::string::npos) << msg;
  msg = errorOf(kRobotLine, {"controller.nope=1"});
  EXPECT_NE(msg.find("unknown key 'controller.nope'"), std::string::npos) << msg;
  msg = errorOf(kRobotLine, {"controller.type"});
  EXPECT_NE(msg.find("expected KEY=VALUE"), std::string::npos) << msg;
}

TEST(ScenarioConfigTest, ExpandedScenarioReadsBackToTheSameScenario) {
  const Scenario s = parse(
      "name: roundtrip\nseed: 42\nduration_s: 1.25\ncontroller: {type: pid}\n"
      "reference:\n  roll: {type: sine, amplitude_rad: 0.1, frequency_hz: 0.3}\n"
      "disturbance:\n  torque_steps:\n    - {start_s: 0.5, torque_Nm: [0.1, 0.2, 0.3]}\n");
  const std::string once = emitScenario(s);
  const Scenario back = parseScenario(once, "expanded.yaml", kRoot, {});
  EXPECT_EQ(emitScenario(back), once);  // a fixed point: every key written, nothing lost
  EXPECT_EQ(back.seed, 42u);
  EXPECT_EQ(back.controller.type, ControllerType::Pid);
  ASSERT_EQ(back.disturbance.torque_steps.size(), 1u);
  EXPECT_DOUBLE_EQ(back.disturbance.torque_steps[0].torque_Nm.z(), 0.3);
  EXPECT_NE(once.find("rate_hz"), std::string::npos);  // defaults are written out
}

TEST(ScenarioConfigTest, EveryShippedScenarioLoads) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kRoot / "scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(loadScenario(entry.path()));
    ++count;
  }
  EXPECT_GE(count, 4);
}

TEST(ScenarioConfigTest, AListOfManyPointsIsReadWholeAndAnErrorAfterItNamesItsLine) {
  // A power line of 8000 points once took minutes to read (each point copied the document's node
  // memory; bench/ has no timing of it: the test's own time limit is the guard). Every point
  // read, in order, and an unknown key after them named at its line.
  constexpr int kPoints = 8000;
  std::string text = "name: t\nduration_s: 0.1\nrobot: ../assets/robots/pruner.yaml\nmission:\n  type: pruning_job\n"
                     "power_line:\n  points_m:\n";
  for (int i = 0; i < kPoints; ++i) text += "    - [" + std::to_string(i) + ".5, 5.0, 8.0]\n";
  std::string message;
  try {
    skyprune::sim::parseScenario(text + "  bogus: 1\n", "many.yaml", kRoot / "scenarios");
  } catch (const skyprune::sim::ConfigError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("many.yaml:" + std::to_string(8 + kPoints) + ": unknown key 'power_line.bogus'"),
            std::string::npos)
      << message;
  // The points themselves, read as the loader reads them (a job would need a tree besides).
  std::string list = "points_m:\n";
  for (int i = 0; i < kPoints; ++i) list += "  - [" + std::to_string(i) + ".5, 5.0, 8.0]\n";
  std::vector<Eigen::Vector3d> points;
  skyprune::sim::FieldReader reader(YAML::Load(list), "power_line", {"many.yaml", kRoot, true});
  reader.field("points_m", points);
  reader.finish();
  ASSERT_EQ(points.size(), static_cast<std::size_t>(kPoints));
  EXPECT_EQ(points.back(), Eigen::Vector3d(kPoints - 0.5, 5.0, 8.0));
}

TEST(ScenarioConfigTest, ChecksNameOutcomesByTheirTablesAtTheirLines) {
  // The expected ending and failure are read against the same names the summary writes: a wrong
  // one is named at its line with every name it could be; controller_error and depth_limit are
  // among them; an ending that is not one (running) is refused.
  const std::string base = kRobotLine + "name: t\nchecks:\n";
  std::string e = errorOf(base + "  exit_status: finished\n");
  EXPECT_NE(e.find("inline.yaml:4: key 'checks.exit_status': expected one of running completed crashed diverged "
                   "controller_error battery_empty"),
            std::string::npos)
      << e;
  e = errorOf(base + "  cut_failure: jammed\n");
  EXPECT_NE(e.find("inline.yaml:4: key 'checks.cut_failure': expected one of none stall bind pinch gullet_overload "
                   "missed depth_limit"),
            std::string::npos)
      << e;
  e = errorOf(base + "  exit_status: running\n");
  EXPECT_NE(e.find("key 'checks.exit_status': expected how a run ends (completed crashed diverged controller_error "
                   "battery_empty), got 'running'"),
            std::string::npos)
      << e;
  const Scenario s = parse("name: t\nchecks:\n  exit_status: controller_error\n  cut_failure: depth_limit\n");
  EXPECT_EQ(s.checks.exit_status, skyprune::sim::ExitStatus::ControllerError);
  EXPECT_EQ(s.checks.cut_failure, skyprune::cutting::CutFailure::DepthLimit);
  // Written and read back the same.
  EXPECT_EQ(skyprune::sim::emitScenario(parseScenario(skyprune::sim::emitScenario(s), "x.yaml", kRoot / "scenarios")),
            skyprune::sim::emitScenario(s));
}

TEST(ScenarioConfigTest, ASpeciesFileThatIsNotOneIsNamedByItsKey) {
  const auto file = std::filesystem::temp_directory_path() / ("skyprune_not_species_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file) << "just: text\n";
  const std::string e = errorOf(kRobotLine + "name: t\nmission:\n  type: cut\ncutting:\n  species_file: " + file.string() + "\n");
  EXPECT_NE(e.find("key 'cutting.species_file': a species table (" + file.string() + ": expected a mapping 'species:'"),
            std::string::npos)
      << e;
  std::filesystem::remove(file);
}

TEST(ScenarioConfigTest, AnUnknownKeyInABigSectionNamesTheNearestKeysNotAll) {
  // checks: has over twenty keys; the message names the nearest five by spelling and stays short.
  const std::string e = errorOf(kRobotLine + "name: t\nchecks:\n  max_abs_rol_deg: 2\n");
  EXPECT_NE(e.find("inline.yaml:4: unknown key 'checks.max_abs_rol_deg' (expected one of the "), std::string::npos) << e;
  EXPECT_NE(e.find("the nearest: max_abs_roll_deg "), std::string::npos) << e;
  EXPECT_LT(e.size(), 300u) << e;
  // A small section still lists every key.
  const std::string small = errorOf(kRobotLine + "name: t\npower_line:\n  clearence_m: 1\n");
  EXPECT_NE(small.find("(expected one of clearance_m points_m)"), std::string::npos) << small;
}

TEST(ScenarioConfigTest, AnUnknownSpeciesIsNamedAtItsLineWithTheSpeciesKnown) {
  // Like every other field error: the file and line that gave the name, the key, what it could be.
  const std::string cut = kRobotLine +
                          "name: t\nmission:\n  type: cut\ncutting:\n  species_file: ../assets/wood_species.yaml\n"
                          "branch:\n  diameter_m: 0.04\n  species: oak\n";
  std::string e = errorOf(cut);
  EXPECT_NE(e.find("inline.yaml:9: key 'branch.species': expected one of camphor eucalyptus pine poplar willow (from "),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("wood_species.yaml), got 'oak'"), std::string::npos) << e;
  // Given by --set, the --set is named after the scenario it applies to.
  e = errorOf(kRobotLine + "name: t\nmission:\n  type: cut\ncutting:\n  species_file: ../assets/wood_species.yaml\n",
              {"branch.species=teak"});
  EXPECT_NE(e.find("inline.yaml: --set branch.species=teak: key 'branch.species': expected one of camphor "),
            std::string::npos)
      << e;
  // A pruning job's branch: the line of its item's species, the key by index.
  const std::string job = kRobotLine +
                          "name: t\nmission: {type: pruning_job}\ncutting: {species_file: ../assets/wood_species.yaml}\n"
                          "tree:\n  branches:\n    - {diameter_m: 0.03}\n    - diameter_m: 0.04\n      azimuth_deg: 180\n"
                          "      species: birch\n";
  e = errorOf(job);
  EXPECT_NE(e.find("inline.yaml:10: key 'tree.branches.1.species': expected one of camphor eucalyptus "),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("got 'birch'"), std::string::npos) << e;
  e = errorOf(job, {"tree.branches.0.species=larch"});
  EXPECT_NE(e.find("inline.yaml: --set tree.branches.0.species=larch: key 'tree.branches.0.species'"), std::string::npos)
      << e;
  // A known species loads, and the expanded scenario (where it was set is no key) reads back the same.
  const Scenario s = parse("name: t\nmission:\n  type: cut\ncutting:\n  species_file: ../assets/wood_species.yaml\n"
                           "branch:\n  species: pine\n");
  EXPECT_EQ(s.branch.species, "pine");
  EXPECT_EQ(emitScenario(parseScenario(emitScenario(s), "x.yaml", kRoot / "scenarios")), emitScenario(s));
}

TEST(ScenarioConfigTest, EachMissionTypeReadsAndWritesItsOwnKeysOnly) {
  // A key of another type is an unknown key at its line, naming the type whose keys were expected.
  std::string e = errorOf(kRobotLine + "name: t\nmission:\n  type: cut\n  transit_speed_mps: 0.4\n");
  EXPECT_NE(e.find("inline.yaml:5: unknown key 'mission.transit_speed_mps' (expected one of "), std::string::npos) << e;
  EXPECT_NE(e.find("approach_speed_mps"), std::string::npos) << e;
  EXPECT_NE(e.find("the keys of mission type 'cut'"), std::string::npos) << e;
  e = errorOf(kRobotLine + "name: t\nmission:\n  type: hover\n  approach_speed_mps: 0.05\n");
  EXPECT_NE(e.find("inline.yaml:5: unknown key 'mission.approach_speed_mps'"), std::string::npos) << e;
  EXPECT_NE(e.find("the keys of mission type 'hover'"), std::string::npos) << e;
  // The same through --set, against the type the file gave.
  e = errorOf(kRobotLine + "name: t\nmission:\n  type: hover\n", {"mission.path_speed_mps=1"});
  EXPECT_NE(e.find("--set mission.path_speed_mps=1"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'mission.path_speed_mps'"), std::string::npos) << e;
  // A path flies from the hover point: it owns the hover keys and its own.
  const Scenario path = parse("name: t\nmission:\n  type: path\n  hover_point_m: [0, 0, 3]\n  path_speed_mps: 0.7\n");
  EXPECT_DOUBLE_EQ(path.mission.path_speed_mps, 0.7);
  EXPECT_DOUBLE_EQ(path.mission.hover_point_m.z(), 3.0);
  // A job cuts each target as a cut does: it owns the cut's keys and its own.
  const Scenario job = loadScenario(kRoot / "scenarios" / "job_three_branches.yaml",
                                    {"mission.approach_speed_mps=0.05", "mission.transit_speed_mps=0.4"});
  EXPECT_DOUBLE_EQ(job.mission.approach_speed_mps, 0.05);
  EXPECT_DOUBLE_EQ(job.mission.transit_speed_mps, 0.4);
  EXPECT_NE(errorOf(kRobotLine + "name: t\nmission:\n  type: pruning_job\n  hover_point_m: [0, 0, 3]\n")
                .find("unknown key 'mission.hover_point_m'"),
            std::string::npos);
  // The expanded scenario writes the type's keys, and no other type's.
  const std::string hover = emitScenario(parse("name: t\nmission:\n  type: hover\n  hover_point_m: [1, 2, 3]\n"));
  EXPECT_NE(hover.find("hover_point_m"), std::string::npos) << hover;
  EXPECT_EQ(hover.find("approach_speed_mps"), std::string::npos) << hover;
  EXPECT_EQ(hover.find("transit_speed_mps"), std::string::npos) << hover;
  EXPECT_EQ(hover.find("path_end_m"), std::string::npos) << hover;
  const Scenario again = parseScenario(hover, "expanded.yaml", kRoot / "scenarios");
  EXPECT_EQ(again.mission.hover_point_m, Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_EQ(emitScenario(again), hover);
}

TEST(ScenarioConfigTest, AMissionKeyIsCheckedAgainstItsRangeAtItsLine) {
  const std::string e = errorOf(kRobotLine + "name: t\nmission:\n  type: path\n  path_speed_mps: -1\n");
  EXPECT_NE(e.find("inline.yaml:5: key 'mission.path_speed_mps': expected a number > 0"), std::string::npos) << e;
}

TEST(ScenarioConfigTest, SawsAreAListAndSawIsTheOneBladeSpelling) {
  // The shipped robot spells its one blade saw:, read as a list of one.
  const Scenario one = parse("name: t\n");
  ASSERT_EQ(one.robot.saws.size(), 1u);
  EXPECT_EQ(one.robot.saw().spin, skyprune::RotorSpin::Ccw);
  EXPECT_NE(emitScenario(one).find("  saw:\n"), std::string::npos);  // written back as it was spelt
  // The twin: a list of two, each its own blade; blade keys by index through --set.
  const Scenario twin = loadScenario(kRoot / "scenarios" / "paper_cut_45mm_twin_blade.yaml",
                                     {"robot.saws.1.current_limit_A=40"});
  ASSERT_EQ(twin.robot.saws.size(), 2u);
  EXPECT_EQ(twin.robot.saws[1].spin, skyprune::RotorSpin::Cw);
  EXPECT_DOUBLE_EQ(twin.robot.saws[1].motor.current_limit_A, 40.0);
  EXPECT_DOUBLE_EQ(twin.robot.saws[0].motor.current_limit_A, 30.0);
  EXPECT_DOUBLE_EQ(twin.robot.saws[1].blade_centre_m.z(), -0.124);
  const std::string expanded = emitScenario(twin);
  EXPECT_NE(expanded.find("  saws:\n"), std::string::npos) << expanded;
  EXPECT_EQ(emitScenario(parseScenario(expanded, "expanded.yaml", kRoot / "scenarios")), expanded);
  // One blade's key on a robot of two names the spelling that reaches a blade.
  std::string e = errorOf("robot: " + (kRoot / "assets/robots/pruner_twin_blade.yaml").string() + "\nname: t\n",
                          {"robot.saw.current_limit_A=40"});
  EXPECT_NE(e.find("key 'robot.saw': expected a blade's keys as robot.saws.INDEX.KEY (the robot has 2 saws)"),
            std::string::npos) << e;
  // Both spellings at once are refused at the line.
  e = errorOf("robot:\n  file: " + (kRoot / "assets/robots/pruner.yaml").string() +
              "\n  saws: []\n  saw:\n    teeth: 30\nname: t\n");
  EXPECT_NE(e.find("inline.yaml:3: key 'robot.saws': expected either saw: (one saw) or saws: (a list), not both"),
            std::string::npos) << e;
  // A robot without a saw flies, and a cut asks for one.
  const Scenario none = parse("name: t\n", {"robot.saws=[]"});
  EXPECT_TRUE(none.robot.saws.empty());
  e = errorOf(kRobotLine + "name: t\nmission:\n  type: cut\ncutting:\n  species_file: ../assets/wood_species.yaml\n",
              {"robot.saws=[]"});
  EXPECT_NE(e.find("key 'robot.saws': a saw, required for a cut mission (the robot has none)"), std::string::npos) << e;
  // A job flies every blade of the robot.
  const Scenario job = loadScenario(kRoot / "scenarios" / "job_three_branches.yaml",
                                    {"robot=" + (kRoot / "assets/robots/pruner_twin_blade.yaml").string()});
  EXPECT_EQ(job.robot.saws.size(), 2u);
  // A spin axis: by default z_B; tilted, kept as given; one nearer upright than level refused at
  // the key, with what it got.
  const Scenario cut = parse("name: t\nmission:\n  type: cut\ncutting:\n  species_file: ../assets/wood_species.yaml\n");
  EXPECT_EQ(cut.robot.saw().spin_axis_B, Eigen::Vector3d::UnitZ());
  const Scenario tilted =
      parse("name: t\nmission:\n  type: cut\ncutting:\n  species_file: ../assets/wood_species.yaml\n",
            {"robot.saw.spin_axis_B=[0, -0.3420201433, 0.9396926208]"});
  EXPECT_NEAR(tilted.robot.saw().spin_axis_B.y(), -0.3420201433, 1e-12);
  e = errorOf(kRobotLine + "name: t\nmission:\n  type: cut\ncutting:\n  species_file: ../assets/wood_species.yaml\n",
              {"robot.saw.spin_axis_B=[1, 0, 0.2]"});
  EXPECT_NE(e.find("key 'robot.saw.spin_axis_B': expected a direction in B within 60 deg of +z_B (got [1, 0, 0.2])"),
            std::string::npos)
      << e;
}
