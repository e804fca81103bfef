// Running the skyprune binary from a test: its exit code and everything it printed.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

struct BinaryResult {
  int code;
  std::string out;
};

/// Runs `skyprune ARGS` (stderr folded into stdout).
inline BinaryResult runSkyprune(const std::string& args) {
  std::string cmd = "'";  // appended piece by piece: GCC 12 warns (-Wrestrict) on "'" + std::string
  cmd += SKYPRUNE_BINARY;
  cmd += "' ";
  cmd += args;
  cmd += " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 512> buf{};
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = p ? pclose(p) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}
