#pragma once
// Shared by the app tests that run the built `tilth` binary: one call per invocation, giving back
// the exit code and what it printed. Two flavours because the tests ask two different questions:
// `run` merges stderr into the output (the message is what is checked), `run_in` keeps stderr
// apart (stdout is a table that an error line must not pollute).
#include <sys/wait.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "scratch_dir.hpp"

namespace cliapp {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out;  // stdout and stderr together
};

// `tilth ARGS` in the current directory with CI=true (no progress bars), stderr merged into `out`.
inline CliRun run(const std::string& args) {
  const std::string cmd = std::string("CI=true ") + TILTH_BINARY + " " + args + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

struct CmdResult {
  int status = -1;
  std::string out, err;
};

// `tilth ARGS` run inside `cwd`; stdout in `out`, stderr (via cwd/err.txt) in `err`.
inline CmdResult run_in(const std::string& args, const fs::path& cwd) {
  const std::string cmd = "cd '" + cwd.string() + "' && '" + std::string(TILTH_BINARY) + "' " + args + " 2> err.txt";
  CmdResult r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (p && fgets(buf, sizeof buf, p)) r.out += buf;
  const int st = p ? pclose(p) : -1;
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(cwd / "err.txt");
  std::ostringstream s;
  s << e.rdbuf();
  r.err = s.str();
  return r;
}

inline nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(std::ifstream(p)); }
inline void write_json(const fs::path& p, const nlohmann::json& j) { std::ofstream(p) << j.dump(2); }

// A fresh scratch directory per call: tilth_<prefix>_<name>_<pid>_<n> (scratch_dir.hpp).
inline fs::path fresh_dir(const std::string& prefix, const std::string& name) {
  return tilth::testing_support::scratch_dir(prefix + "_" + name);
}

}  // namespace cliapp
