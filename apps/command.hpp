#pragma once
// Sub-commands register themselves: each apps/cmd_*.cpp defines one and a static Registration,
// so adding a command touches no other file.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace tilth::app {

struct Command {
  std::string name;
  std::string summary;
  // Adds options to `sub` and returns the action to run when the sub-command is chosen.
  // The action returns the process exit code.
  std::function<std::function<int()>(CLI::App& sub)> setup;
};

std::vector<Command>& commands();

struct Registration {
  explicit Registration(Command c) { commands().push_back(std::move(c)); }
};

}  // namespace tilth::app
