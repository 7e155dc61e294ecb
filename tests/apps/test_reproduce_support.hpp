#pragma once
// Shared by the app tests of `tilth reproduce` and the reference data: run the built binary,
// read files, scratch directories.
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "scratch_dir.hpp"

namespace reproapp {

namespace fs = std::filesystem;

struct CmdResult {
  int status = -1;
  std::string output;
};
inline CmdResult shell(const std::string& cmd_in_dir, const fs::path& cwd) {
  const std::string cmd = "cd '" + cwd.string() + "' && " + cmd_in_dir + " 2>&1";
  CmdResult r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (p && fgets(buf, sizeof buf, p)) r.output += buf;
  const int st = p ? pclose(p) : -1;
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}
inline CmdResult tilth(const std::string& args, const fs::path& cwd) { return shell("'" + std::string(TILTH_BINARY) + "' " + args, cwd); }

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
inline fs::path temp_dir(const std::string& name) { return tilth::testing_support::scratch_dir("reproapp_" + name); }
inline fs::path source(const std::string& rel) { return fs::path(TILTH_SOURCE_DIR) / rel; }

}  // namespace reproapp
