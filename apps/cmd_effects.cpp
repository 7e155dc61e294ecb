// `tilth effects`: the registered candidate effects, their parameters and the covariates they act
// along (text, or --json).
#include <iostream>

#include <fmt/format.h>

#include "command.hpp"
#include "tilth/calibration/effects/effect.hpp"

namespace {
using namespace tilth::calibration;

tilth::app::Registration reg{{"effects", "List the registered candidate effects and their parameters",
                              [](CLI::App& sub) {
                                auto json = std::make_shared<bool>(false);
                                sub.add_flag("--json", *json, "Print the registry as JSON");
                                return [json]() {
                                  register_builtin_effects();
                                  if (*json) {
                                    nlohmann::json a = nlohmann::json::array();
                                    for (const auto& e : registered_effects()) a.push_back(e.to_json());
                                    std::cout << a.dump(2) << "\n";
                                    return 0;
                                  }
                                  for (const auto& e : registered_effects()) {
                                    std::cout << fmt::format("{}: {}\n  model: {}\n  acts along: ", e.name, e.description,
                                                             e.citation);
                                    for (std::size_t i = 0; i < e.covariates.size(); ++i)
                                      std::cout << (i ? ", " : "") << e.covariates[i];
                                    std::cout << "\n";
                                    for (const auto& p : e.parameters)
                                      std::cout << fmt::format(
                                          "  {:<16} [{}] neutral {:g}, bounds [{:g}, {:g}], {} scale, step {:g} ({}): {}\n",
                                          p.name, p.unit, p.neutral, p.lower, p.upper, p.scale, p.step(),
                                          to_string(p.resolved_step_rule()), p.meaning);
                                    for (const auto& [n, v] : e.constants)
                                      std::cout << fmt::format("  {:<16} constant, default {:g} (never fitted)\n", n, v);
                                  }
                                  return 0;
                                };
                              }}};
}  // namespace
