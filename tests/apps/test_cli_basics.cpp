// What a new user meets first: `tilth --version` names the project version of CMakeLists.txt and
// the solver version the run store records; `tilth --help` lists the exit codes, and the codes it
// lists are the ones the binary returns; every sub-command's --help works, and every summary and
// option description is written in one style (a capital letter first, no closing period).
#include <algorithm>
#include <cctype>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli_support.hpp"
#include "tilth/solver/version.hpp"

namespace {

using cliapp::run;

// project(tilth VERSION X.Y.Z ...) of the top-level CMakeLists.txt.
std::string cmake_project_version() {
  std::ifstream f(std::string(TILTH_SOURCE_DIR) + "/CMakeLists.txt");
  std::stringstream s;
  s << f.rdbuf();
  std::smatch m;
  const std::string text = s.str();
  if (!std::regex_search(text, m, std::regex(R"(project\(tilth\s+VERSION\s+([0-9]+\.[0-9]+\.[0-9]+))"))) return "";
  return m[1];
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// CLI11 prints "  NAME<padding to column 30>DESCRIPTION"; a name of 30 characters or more stands
// alone and its description follows on the next line, indented by 30 spaces.
constexpr std::size_t kColumn = 30;

struct HelpEntry {
  std::string name, description;
};

// The entries of the Positionals:, Options: and Subcommands: sections of a --help text.
std::vector<HelpEntry> help_entries(const std::string& help) {
  std::vector<HelpEntry> entries;
  const auto lines = lines_of(help);
  bool in_section = false;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    if (l == "Positionals:" || l == "Options:" || l == "Subcommands:") {
      in_section = true;
      continue;
    }
    if (l.empty()) in_section = false;
    if (!in_section || l.size() <= kColumn) continue;
    const bool continuation = l.compare(0, kColumn, std::string(kColumn, ' ')) == 0;
    const bool followed_by_continuation = i + 1 < lines.size() && lines[i + 1].size() > kColumn &&
                                          lines[i + 1].compare(0, kColumn, std::string(kColumn, ' ')) == 0;
    if (continuation) {
      if (!entries.empty() && entries.back().description.empty()) entries.back().description = l.substr(kColumn);
    } else if (followed_by_continuation) {
      entries.push_back({l, ""});  // a long name; its description is on the next line
    } else {
      entries.push_back({l.substr(0, kColumn), l.substr(kColumn)});
    }
  }
  return entries;
}

// The sub-command names listed by `tilth --help`.
std::vector<std::string> subcommands(const std::string& help) {
  std::vector<std::string> names;
  const auto lines = lines_of(help);
  bool in_section = false;
  for (const auto& l : lines) {
    if (l == "Subcommands:") {
      in_section = true;
      continue;
    }
    if (l.empty()) in_section = false;
    if (in_section && l.size() > 2) names.push_back(l.substr(2, l.find(' ', 2) - 2));
  }
  return names;
}

void expect_one_style(const std::string& where, const std::string& help) {
  const auto entries = help_entries(help);
  EXPECT_FALSE(entries.empty()) << where << ": no entries found in\n" << help;
  for (const auto& e : entries) {
    const std::string& d = e.description;
    ASSERT_FALSE(d.empty()) << where << ": " << e.name << " has no description";
    EXPECT_TRUE(std::isupper(static_cast<unsigned char>(d.front()))) << where << ": " << e.name << ": '" << d << "'";
    EXPECT_NE(d.back(), '.') << where << ": " << e.name << ": '" << d << "'";
  }
}

}  // namespace

TEST(CliBasics, VersionNamesTheCmakeProjectVersionAndTheRecordedSolverVersion) {
  const std::string version = cmake_project_version();
  ASSERT_FALSE(version.empty()) << "no project(tilth VERSION ...) in CMakeLists.txt";
  const auto r = run("--version");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto lines = lines_of(r.out);
  ASSERT_GE(lines.size(), 2u) << r.out;
  EXPECT_EQ(lines[0], "tilth " + version);
  // The string tilth::solver::version() returns is what every DEM result stores as solver_version.
  EXPECT_EQ(lines[1].rfind(std::string("solver_version ") + tilth::solver::version() + " ", 0), 0u) << lines[1];
}

TEST(CliBasics, HelpListsTheExitCodes) {
  const auto r = run("--help");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto at = r.out.find("Exit codes:");
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string footer = r.out.substr(at);
  EXPECT_NE(footer.find("\n  0  Success"), std::string::npos) << footer;
  EXPECT_NE(footer.find("\n  1  tilth validate"), std::string::npos) << footer;
  EXPECT_NE(footer.find("\n  2  Bad input or error"), std::string::npos) << footer;
  EXPECT_NE(footer.find("\n  3  tilth simulate"), std::string::npos) << footer;
  EXPECT_EQ(footer.find("\n  4 "), std::string::npos) << footer;
}

TEST(CliBasics, TheListedExitCodesAreTheOnesReturned) {
  const auto dir = cliapp::fresh_dir("cli_basics", "codes");
  // 1: a well-formed JSON file that is neither a data set nor a job.
  cliapp::write_json(dir / "neither.json", nlohmann::json{{"hello", 1}});
  const auto faults = run("validate " + (dir / "neither.json").string());
  EXPECT_EQ(faults.code, 1) << faults.out;
  EXPECT_NE(faults.out.find("neither.json"), std::string::npos) << faults.out;
  // 2: a usage error, an unknown sub-command, a file that is not JSON.
  EXPECT_EQ(run("validate").code, 2);
  EXPECT_EQ(run("fit --no-such-option x").code, 2);
  EXPECT_EQ(run("no-such-command").code, 2);
  EXPECT_EQ(run("").code, 2);
  std::ofstream(dir / "broken.json") << "{ not json";
  const auto broken = run("validate " + (dir / "broken.json").string());
  EXPECT_EQ(broken.code, 1) << broken.out;  // validate reports a broken file as a fault
  const auto bad_sim = run("simulate " + (dir / "broken.json").string());
  EXPECT_EQ(bad_sim.code, 2) << bad_sim.out;
  EXPECT_NE(bad_sim.out.find("broken.json"), std::string::npos) << bad_sim.out;
  // 0: --help and --version.
  EXPECT_EQ(run("--help").code, 0);
  EXPECT_EQ(run("--version").code, 0);
}

TEST(CliBasics, EverySubcommandHelpExitsZeroAndIsWrittenInOneStyle) {
  const auto main_help = run("--help");
  ASSERT_EQ(main_help.code, 0) << main_help.out;
  expect_one_style("tilth --help", main_help.out);
  const auto names = subcommands(main_help.out);
  // The sub-commands every user meets (the list is the binary's, this is a floor).
  for (const char* n : {"demo", "diagnose", "fit", "reproduce", "simulate", "validate"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n << " missing from\n" << main_help.out;
  for (const auto& n : names) {
    const auto r = run(n + " --help");
    EXPECT_EQ(r.code, 0) << n << "\n" << r.out;
    EXPECT_NE(r.out.find("Usage:"), std::string::npos) << n << "\n" << r.out;
    expect_one_style("tilth " + n + " --help", r.out);
  }
}
