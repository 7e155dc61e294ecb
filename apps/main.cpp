// tilth: calibrate DEM soil models against laboratory data.
#include <algorithm>
#include <exception>
#include <iostream>
#include <string>

#include "command.hpp"
#include "threads_warning.hpp"
#include "tilth/solver/version.hpp"

namespace tilth::app {
std::vector<Command>& commands() {
  static std::vector<Command> all;
  return all;
}
}  // namespace tilth::app

namespace {

// The exit codes, as the sub-commands return them (listed at the end of `tilth --help`).
constexpr int kExitBadInput = 2;
const char* const kExitCodes =
    "Exit codes:\n"
    "  0  Success\n"
    "  1  tilth validate: at least one file has a fault (each is listed with file and field)\n"
    "  2  Bad input or error: a usage error (unknown option, missing or invalid argument), or an input\n"
    "     file, field or run the command rejects; one message on stderr names it\n"
    "  3  tilth simulate: a soil bin whose draft reached no steady state (results written, draft not averaged)\n";

// `tilth --version`: the project version, and the solver version the run store records with each
// DEM run (a stored run from another solver version is not reused).
std::string version_text() {
  return std::string("tilth ") + TILTH_VERSION + "\nsolver_version " + tilth::solver::version() +
         " (recorded with every DEM run in the run store)";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tilth::app;
  CLI::App app{"tilth: calibrate discrete-element soil models against laboratory measurements"};
  app.require_subcommand(1);
  app.set_version_flag("--version", version_text, "Print the tilth and solver versions and exit");
  auto& cmds = commands();
  std::sort(cmds.begin(), cmds.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  std::function<int()> action;
  for (auto& c : cmds) {
    CLI::App* sub = app.add_subcommand(c.name, c.summary);
    auto act = c.setup(*sub);
    sub->callback([&action, act] { action = act; });
  }
  app.footer(kExitCodes);  // after the sub-commands, which would otherwise inherit it
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end here with 0; a usage error is bad input like any other.
    return app.exit(e) == 0 ? 0 : kExitBadInput;
  }
  warn_if_threads_exceed_cores(app, std::cerr);
  try {
    return action ? action() : kExitBadInput;  // no sub-command chosen (require_subcommand stops that first)
  } catch (const std::exception& e) {
    std::cerr << "tilth: error: " << e.what() << "\n";
    return kExitBadInput;
  }
}
