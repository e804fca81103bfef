// Seeded mutations of scenario text for the loader fuzz (tests/sim) and the command-line fuzz
// (tests/scenarios): character edits, hostile values (huge, NaN, invalid UTF-8, deep nesting, huge
// lists, aliases, duplicate keys) and hostile paths (directories, devices, FIFOs, symbolic-link
// loops, too-long paths, /proc files, another file's content) put where the scenario names a file.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <vector>

namespace skyprune::fuzz {

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Special files the path mutations point at, made once in `dir`: a folder, a FIFO, a symbolic-link
/// loop, a dangling link, an unreadable-looking long path.
struct HostilePaths {
  std::vector<std::string> paths;
  explicit HostilePaths(const std::filesystem::path& dir) {
    namespace fs = std::filesystem;
    fs::create_directories(dir / "a_folder.yaml");
    const fs::path fifo = dir / "fifo.yaml";
    if (!fs::exists(fifo)) ::mkfifo(fifo.c_str(), 0600);
    std::error_code ec;
    if (!fs::is_symlink(dir / "loop1.yaml")) {
      fs::create_symlink(dir / "loop2.yaml", dir / "loop1.yaml", ec);
      fs::create_symlink(dir / "loop1.yaml", dir / "loop2.yaml", ec);
    }
    if (!fs::is_symlink(dir / "dangling.yaml")) fs::create_symlink(dir / "nowhere.yaml", dir / "dangling.yaml", ec);
    paths = {(dir / "a_folder.yaml").string(),
             fifo.string(),
             (dir / "loop1.yaml").string(),
             (dir / "dangling.yaml").string(),
             "/proc/self/mem",
             "/proc/self/status",
             "/proc/self/environ",
             "/proc/self/cwd",
             "/dev/zero",
             "/dev/null",
             "/etc/passwd",
             "/",
             ".",
             "",
             std::string(300, 'n') + ".yaml",
             "/" + std::string(5000, 'p'),
             std::string(2000, 'd') + "/../x.obj",
             "no_such_file.obj",
             "/etc/hostname/x"};
  }
};

/// One random edit of the text. `hostile` (may be empty) supplies paths for the path edits.
inline std::string mutate(std::string text, std::mt19937_64& rng, const std::vector<std::string>& hostile) {
  if (text.empty()) return text;
  const char alphabet[] = " :-[]{},#\n\t0123456789.eE+-abcxyz_\"'&*!|>%@`";
  auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  // Where a value starts (after ": ") and ends, from a random point on.
  auto valueSpan = [&](std::size_t& start, std::size_t& len) {
    const auto colon = text.find(": ", pick(text.size()));
    if (colon == std::string::npos) return false;
    const auto eol = text.find('\n', colon);
    start = colon + 2;
    len = (eol == std::string::npos ? text.size() : eol) - start;
    return true;
  };
  std::size_t start = 0, len = 0;
  switch (pick(12)) {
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
    case 4: {  // a line given twice: a duplicate key
      std::vector<std::string> lines;
      std::stringstream ss(text);
      for (std::string l; std::getline(ss, l);) lines.push_back(l);
      const std::size_t i = pick(lines.size());
      lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(i), lines[i]);
      text.clear();
      for (const auto& l : lines) text += l + "\n";
      break;
    }
    case 5:  // bytes that are not UTF-8, a NUL, a BOM, control characters
      text.insert(pick(text.size()), std::vector<std::string>{"\xff", "\xc3\x28", "\xed\xa0\x80", "\xef\xbb\xbf",
                                                              std::string(1, '\0'), "\x01\x1b[2J", "\xf4\x90\x80\x80",
                                                              "\xe2\x82"}[pick(8)]);
      break;
    case 6:  // a huge value, one long line
      if (valueSpan(start, len)) {
        const std::string huge[] = {std::string(100000, '9'), std::string(100000, 'x'), "1e" + std::string(400, '9'),
                                    "\"" + std::string(50000, 'q') + "\""};
        text.replace(start, len, huge[pick(4)]);
      }
      break;
    case 7:  // deep nesting, a huge list, aliases
      if (valueSpan(start, len)) {
        const std::size_t depth = 1 + pick(5000);
        const std::string values[] = {std::string(depth, '[') + std::string(depth, ']'),
                                      std::string(depth, '{') + std::string(depth, '}'),
                                      [&] {
                                        std::string l = "[";
                                        for (int i = 0; i < 20000; ++i) l += "{start_s: 0, end_s: 1},";
                                        return l + "]";
                                      }(),
                                      "&a [1, 2, 3]", "*a", "!!binary aGVsbG8=", "!<tag:x> 3"};
        text.replace(start, len, values[pick(7)]);
      }
      break;
    case 8:  // a hostile path where a path is (robot:, species_file:, mesh:) or anywhere
      if (!hostile.empty()) {
        const char* keys[] = {"robot: ", "species_file: ", "mesh: ", "plugin: "};
        const std::string key = keys[pick(4)];
        const auto at = text.find(key);
        const std::string p = hostile[pick(hostile.size())];
        if (at != std::string::npos) {
          const auto eol = text.find('\n', at);
          text.replace(at + key.size(), (eol == std::string::npos ? text.size() : eol) - at - key.size(), "'" + p + "'");
        } else if (key == "mesh: ") {
          text += "branch:\n  mesh: '" + p + "'\n";
        } else {
          text += key + "'" + p + "'\n";
        }
      }
      break;
    case 9:  // a key that exists under another section, or an unknown one
      text.insert(pick(text.size()), std::vector<std::string>{"\nrobot: {mass_kg: 1e308}\n", "\nzz" + std::string(500, 'k') +
                                                              ": 1\n", "\n? [a, b]\n: 1\n", "\n<<: {x: 1}\n"}[pick(4)]);
      break;
    default: {
      if (valueSpan(start, len)) {
        const char* values[] = {"-1", "1e309", "nan", "[]", "{}", "~", "true", "\"x\"", "[1, 2]", "0", "999999",
                                "1e-320", "-0", ".inf", "0x10", "1e308", "4.9e-324", "18446744073709551616"};
        text.replace(start, len, values[pick(18)]);
      }
    }
  }
  return text;
}

/// A few edits (1 to 4) of `original`.
inline std::string mutant(const std::string& original, std::mt19937_64& rng, const std::vector<std::string>& hostile) {
  std::string text = original;
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits; ++e) text = mutate(text, rng, hostile);
  return text;
}

/// A bad-input message as the contract has it: short, one file:line or a key named, no other
/// file's content. Returns what is wrong ("" when nothing is).
inline std::string messageProblem(const std::string& msg) {
  if (msg.size() > 1500) return "longer than 1500 bytes (" + std::to_string(msg.size()) + ")";
  if (msg.find("root:x:0:0") != std::string::npos) return "echoes /etc/passwd";
  if (msg.find("VmPeak") != std::string::npos || msg.find("PATH=") != std::string::npos) return "echoes a /proc file";
  // A key, a --set, or (usage errors) the option at fault.
  const bool has_key = msg.find("key '") != std::string::npos || msg.find("--") != std::string::npos;
  bool has_line = false;
  for (std::size_t i = msg.find(".yaml:"); i != std::string::npos; i = msg.find(".yaml:", i + 1)) {
    if (i + 6 < msg.size() && msg[i + 6] >= '0' && msg[i + 6] <= '9') has_line = true;
  }
  const bool names_file = msg.find(".yaml") != std::string::npos || msg.find("/") != std::string::npos ||
                          msg.find("file '") != std::string::npos;
  if (!has_key && !has_line && !names_file) return "names neither a file:line nor a key";
  return "";
}

}  // namespace skyprune::fuzz
