// `tilth effects`: the registered candidate effects, their parameters, the covariates they act
// along and the solver part that realises each in the DEM (text, or --json).
#include <iostream>

#include <fmt/format.h>

#include "command.hpp"
#include "tilth/calibration/effects/effect.hpp"
#include "tilth/solver/effect_parts.hpp"

namespace {
using namespace tilth::calibration;

// "  DEM: solver part P in soil_bin, shear_box; its parameters as the effect's names map them."
void print_solver_part(const Effect& e) {
  if (e.solver_part.empty()) {
    std::cout << "  DEM: none (analytic surrogate only)\n";
    return;
  }
  const tilth::solver::EffectPartType* part = tilth::solver::find_effect_part(e.solver_part);
  if (!part) {
    std::cout << fmt::format("  DEM: solver part '{}' is not registered\n", e.solver_part);
    return;
  }
  std::string kinds;
  for (const auto& k : part->acts_in)
    if (e.acts_in_dem(k)) kinds += (kinds.empty() ? "" : ", ") + k;
  std::cout << fmt::format("  DEM: solver part {} (\"effects\": {{\"{}\": {{...}}}}), acts in: {}\n", part->name, part->name, kinds);
  for (const auto& [ours, theirs] : e.solver_parameters) {
    const auto& p = part->parameter(theirs);
    std::cout << fmt::format("    {:<26} -> {:<16} [{}] default {:g}, valid [{:g}, {:g}]\n", ours, theirs, p.unit, p.neutral,
                             p.lower, p.upper);
  }
}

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
                                    print_solver_part(e);
                                  }
                                  return 0;
                                };
                              }}};
}  // namespace
