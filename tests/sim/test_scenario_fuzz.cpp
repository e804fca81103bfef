// Mutated scenario files never crash the loader: each either loads or is a ConfigError with a short
// message naming the file and line or the key.
#include "sim/config_io.h"
#include "fuzz_mutations.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <typeinfo>
#include <random>
#include <sstream>

using skyprune::sim::ConfigError;
using skyprune::sim::isValidUtf8;
using skyprune::sim::parseScenario;

using skyprune::fuzz::slurp;

TEST(ScenarioFuzzTest, MutatedScenariosLoadOrFailCleanly) {
  // 600 seeded mutants of two shipped scenarios, 1 to 4 edits each. Anything but success or a
  // ConfigError (another exception type, a crash) fails; the failing input is printed.
  const std::string root = SKYPRUNE_SOURCE_DIR;
  for (const char* name : {"paper_cut_45mm.yaml", "paper_disturbance.yaml"}) {
    const std::string original = slurp(root + "/scenarios/" + name);
    std::mt19937_64 rng(20261214);
    int loaded = 0, rejected = 0;
    for (int trial = 0; trial < 300; ++trial) {
      std::string text = original;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits; ++e) text = skyprune::fuzz::mutate(text, rng, {});  // no hostile paths here
      try {
        parseScenario(text, name, root + "/scenarios", {});
        ++loaded;
      } catch (const ConfigError&) {
        ++rejected;
      } catch (const std::exception& e) {
        ADD_FAILURE() << name << " trial " << trial << ": " << e.what() << "\n--- input ---\n" << text;
      }
    }
    EXPECT_GT(rejected, 30) << name;  // the mutations do break things
    EXPECT_GT(loaded, 0) << name;     // and some harmless ones load
  }
}

TEST(ScenarioFuzzTest, HostileInputsAreConfigErrorsWithShortMessages) {
  // 2400 seeded mutants of four shipped scenarios (two cut missions), each with 1 to 4 edits drawn
  // from every class of fuzz_mutations.h: duplicate keys, invalid UTF-8, NUL bytes, huge values,
  // deep nesting, huge lists, aliases and tags, and paths that are folders, FIFOs, devices,
  // symbolic-link loops, /proc files, system files or too long. Every outcome is a load or a
  // ConfigError whose message is short, valid UTF-8, names a file:line or a key and echoes no other
  // file. More: SKYPRUNE_FUZZ_COUNT (per scenario; bench/fuzz_inputs.sh).
  const std::string root = SKYPRUNE_SOURCE_DIR;
  const std::filesystem::path tmp = std::filesystem::temp_directory_path() / "skyprune-loader-fuzz";
  const skyprune::fuzz::HostilePaths hostile(tmp);
  const char* env = std::getenv("SKYPRUNE_FUZZ_COUNT");
  const int per_scenario = env != nullptr ? std::max(1, std::atoi(env)) : 600;
  int loaded = 0, rejected = 0;
  for (const char* name : {"paper_cut_45mm.yaml", "paper_sine.yaml", "cut_bind_gust.yaml", "takeoff_hover.yaml"}) {
    const std::string original = slurp(root + "/scenarios/" + name);
    std::mt19937_64 rng(20270107);
    for (int trial = 0; trial < per_scenario; ++trial) {
      const std::string text = skyprune::fuzz::mutant(original, rng, hostile.paths);
      try {
        parseScenario(text, name, root + "/scenarios", {});
        ++loaded;
      } catch (const ConfigError& e) {
        ++rejected;
        const std::string msg = e.what();
        const std::string problem = skyprune::fuzz::messageProblem(msg);
        if (!problem.empty() || !isValidUtf8(msg)) {
          ADD_FAILURE() << name << " trial " << trial << ": message " << (problem.empty() ? "not UTF-8" : problem)
                        << ": " << msg.substr(0, 400) << "\n--- input (first 2000 bytes) ---\n" << text.substr(0, 2000);
        }
      } catch (const std::exception& e) {
        ADD_FAILURE() << name << " trial " << trial << ": " << typeid(e).name() << ": " << e.what()
                      << "\n--- input (first 2000 bytes) ---\n" << text.substr(0, 2000);
      }
    }
  }
  EXPECT_GT(rejected, per_scenario);
  EXPECT_GT(loaded, 0);
}

TEST(ScenarioFuzzTest, DuplicateKeysAreBadInputAtEveryLevel) {
  const std::string root = SKYPRUNE_SOURCE_DIR;
  const std::string base = slurp(root + "/scenarios/paper_step.yaml");
  for (const std::string& extra : {std::string("seed: 1\nseed: 2\n"), std::string("physics:\n  rate_hz: 1000\n  rate_hz: 500\n"),
                                   std::string("checks: {max_abs_roll_deg: 1, max_abs_roll_deg: 2}\n")}) {
    try {
      parseScenario("duration_s: 1\n" + extra + base.substr(base.find("\nseed:") + 1), "dup.yaml", root + "/scenarios");
      ADD_FAILURE() << "accepted: " << extra;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("given twice"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("dup.yaml:"), std::string::npos) << e.what();
    }
  }
}

TEST(ScenarioFuzzTest, ClipTextCutsAtCharacterBoundariesAndHidesBadBytes) {
  using skyprune::sim::clipText;
  EXPECT_EQ(clipText("short"), "short");
  EXPECT_EQ(clipText(std::string(100, 'x'), 10), std::string(10, 'x') + "... (100 bytes)");
  EXPECT_EQ(clipText("a\xff\nb"), "a??b");
  EXPECT_EQ(clipText("\xc3\xa9\xc3\xa9\xc3\xa9", 3), "\xc3\xa9\xc3\xa9... (6 bytes)");
  EXPECT_TRUE(isValidUtf8("\xc3\xa9 \xe2\x82\xac \xf0\x9f\x8c\xb3"));
  EXPECT_FALSE(isValidUtf8("\xed\xa0\x80"));  // a surrogate
  EXPECT_FALSE(isValidUtf8("\xc0\xaf"));      // overlong
  EXPECT_FALSE(isValidUtf8("\xe2\x82"));      // cut short
}
