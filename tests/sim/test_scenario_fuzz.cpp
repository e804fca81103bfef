// Mutated scenario files never crash the loader: each either loads or is a ConfigError.
#include "sim/config_io.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

using skyprune::sim::ConfigError;
using skyprune::sim::parseScenario;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// One random edit: delete, duplicate or replace a character, swap two lines, or change a value.
std::string mutate(std::string text, std::mt19937_64& rng) {
  if (text.empty()) return text;
  const char alphabet[] = " :-[]{},#\n\t0123456789.eE+-abcxyz_\"'&*!|>%@`";
  auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  switch (pick(5)) {
    case 0:
      text.erase(pick(text.size()), 1);
      break;
    case 1: {
      const std::size_t i = pick(text.size());
      text.insert(i, 1, text[i]);
      break;
    }
    case 2:
      text[pick(text.size())] = alphabet[pick(sizeof(alphabet) - 1)];
      break;
    case 3: {
      std::vector<std::string> lines;
      std::stringstream ss(text);
      for (std::string l; std::getline(ss, l);) lines.push_back(l);
      if (lines.size() > 1) std::swap(lines[pick(lines.size())], lines[pick(lines.size())]);
      text.clear();
      for (const auto& l : lines) text += l + "\n";
      break;
    }
    default: {
      const auto colon = text.find(": ", pick(text.size()));
      if (colon != std::string::npos) {
        const auto eol = text.find('\n', colon);
        const char* values[] = {"-1", "1e309", "nan", "[]", "{}", "~", "true", "\"x\"", "[1, 2]", "0", "999999"};
        text.replace(colon + 2, (eol == std::string::npos ? text.size() : eol) - colon - 2, values[pick(11)]);
      }
    }
  }
  return text;
}

}  // namespace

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
      for (int e = 0; e < edits; ++e) text = mutate(text, rng);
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
