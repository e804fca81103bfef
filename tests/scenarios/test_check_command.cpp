// skyprune check as CI uses it: exit codes, the table's closing line, JUnit XML.
#include "run_binary.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

namespace {

const std::filesystem::path kRoot = SKYPRUNE_SOURCE_DIR;

std::filesystem::path tempDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("skyprune_test_check_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace

TEST(CheckCommandTest, PassingScenariosExitZeroAndWriteJunit) {
  const auto dir = tempDir("pass");
  const BinaryResult r = runSkyprune("check " + (kRoot / "scenarios/paper_step.yaml").string() + " " +
                              (kRoot / "scenarios/cut_missed.yaml").string() + " -j 2 --out " + (dir / "runs").string() +
                              " --junit " + (dir / "junit.xml").string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("2 passed, 0 failed"), std::string::npos) << r.out;
  std::ifstream in(dir / "junit.xml");
  std::stringstream xml;
  xml << in.rdbuf();
  EXPECT_NE(xml.str().find("<testsuite name=\"skyprune check\" tests=\"2\" failures=\"0\""), std::string::npos) << xml.str();
  EXPECT_NE(xml.str().find("name=\"cut_missed\""), std::string::npos);
}

TEST(CheckCommandTest, AFailingCheckExitsOneAndNamesIt) {
  const auto dir = tempDir("fail");
  // Expect the wrong outcome of a scenario: the check must fail, and say which.
  const BinaryResult r = runSkyprune("check " + (kRoot / "scenarios/cut_missed.yaml").string() +
                              " --set checks.cut_failure=stall --set duration_s=3.0 --out " + (dir / "runs").string() +
                              " --junit " + (dir / "junit.xml").string() + " --video-on-fail " +
                              (dir / "videos").string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("cut_failure"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("FAIL"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 passed, 1 failed"), std::string::npos) << r.out;
  std::ifstream in(dir / "junit.xml");
  std::stringstream xml;
  xml << in.rdbuf();
  EXPECT_NE(xml.str().find("<failure message=\"cut_failure: value &quot;"), std::string::npos) << xml.str();
  // The failing scenario's video is kept for the CI artifact.
  EXPECT_TRUE(std::filesystem::exists(dir / "videos/cut_missed.mp4")) << r.out;
}

TEST(CheckCommandTest, BadInputExitsTwoBeforeRunningAnything) {
  const auto dir = tempDir("bad");
  std::ofstream(dir / "bad.yaml") << "robot: " << (kRoot / "assets/robots/pruner.yaml").string() << "\nduration_s: -3\n";
  std::ofstream(dir / "bad2.yaml") << "robot: " << (kRoot / "assets/robots/pruner.yaml").string() << "\nsed: 1\n";
  const BinaryResult r = runSkyprune("check " + (kRoot / "scenarios/paper_step.yaml").string() + " " + (dir / "bad.yaml").string() +
                              " " + (dir / "bad2.yaml").string() + " --out " + (dir / "runs").string() + " --junit " +
                              (dir / "junit.xml").string());
  EXPECT_EQ(r.code, 2) << r.out;
  // Every bad scenario is named, not only the first.
  EXPECT_NE(r.out.find("bad.yaml:2: key 'duration_s'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bad2.yaml:2: unknown key 'sed'"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "runs")) << "nothing runs when any input is bad";
  // The JUnit file says why: an <error> per bad scenario, the good one skipped.
  std::ifstream in(dir / "junit.xml");
  std::stringstream xml;
  xml << in.rdbuf();
  const std::string x = xml.str();
  EXPECT_NE(x.find("tests=\"3\" failures=\"0\" errors=\"2\" skipped=\"1\""), std::string::npos) << x;
  EXPECT_NE(x.find("<error type=\"bad_input\" message=\"" + (dir / "bad.yaml").string() + ":2: key 'duration_s'"),
            std::string::npos)
      << x;
  EXPECT_NE(x.find("name=\"paper_step\" time=\"0.000\">\n    <skipped message=\"not run: 2 of the scenarios given are bad input\"/>"),
            std::string::npos)
      << x;
  EXPECT_FALSE(std::filesystem::exists(dir / "junit.xml.tmp"));
}

TEST(CheckCommandTest, AJunitFileThatCannotBeWrittenIsBadInputBeforeRunning) {
  const auto dir = tempDir("bad_junit");
  const BinaryResult r = runSkyprune("check " + (kRoot / "scenarios/paper_step.yaml").string() + " --out " +
                                     (dir / "runs").string() + " --junit " + (dir / "no_such_folder/junit.xml").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--junit"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("its folder does not exist"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "runs"));
}

TEST(CheckCommandTest, ACrashedRunIsAJunitErrorWithItsReasonAndTheSuiteIsTimed) {
  const auto dir = tempDir("crash");
  // A 60 N m roll torque from the start tips the airframe past 80 deg: the run ends as crashed.
  const BinaryResult r = runSkyprune("check " + (kRoot / "scenarios/paper_step.yaml").string() +
                                     " --set duration_s=1.0 --set 'disturbance.torque_steps=[{start_s: 0, end_s: 1, "
                                     "torque_Nm: [60, 0, 0]}]' --out " + (dir / "runs").string() + " --junit " +
                                     (dir / "junit.xml").string());
  EXPECT_EQ(r.code, 1) << r.out;
  std::ifstream in(dir / "junit.xml");
  std::stringstream xml;
  xml << in.rdbuf();
  const std::string x = xml.str();
  EXPECT_NE(x.find("failures=\"0\" errors=\"1\" skipped=\"0\" time=\""), std::string::npos) << x;
  EXPECT_NE(x.find("timestamp=\""), std::string::npos) << x;
  EXPECT_NE(x.find("<error message=\"crashed: tilt exceeded 80 deg\""), std::string::npos) << x;
  EXPECT_EQ(x.find("<failure"), std::string::npos) << x;
  EXPECT_NE(x.find("<system-out>run folder: " + (dir / "runs" / "paper_step").string()), std::string::npos) << x;
  EXPECT_NE(x.find("max_abs_roll_deg: "), std::string::npos) << x;
}
