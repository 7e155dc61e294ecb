// tilth: calibrate DEM soil models against laboratory data.
#include <algorithm>
#include <exception>
#include <iostream>

#include "command.hpp"

namespace tilth::app {
std::vector<Command>& commands() {
  static std::vector<Command> all;
  return all;
}
}  // namespace tilth::app

int main(int argc, char** argv) {
  using namespace tilth::app;
  CLI::App app{"tilth: calibrate discrete-element soil models against laboratory measurements"};
  app.require_subcommand(1);
  auto& cmds = commands();
  std::sort(cmds.begin(), cmds.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  std::function<int()> action;
  for (auto& c : cmds) {
    CLI::App* sub = app.add_subcommand(c.name, c.summary);
    auto act = c.setup(*sub);
    sub->callback([&action, act] { action = act; });
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return action ? action() : 1;
  } catch (const std::exception& e) {
    std::cerr << "tilth: error: " << e.what() << "\n";
    return 2;
  }
}
