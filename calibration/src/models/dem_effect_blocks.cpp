// Effect blocks for the DEM simulators (see dem_effect_blocks.hpp).
#include "dem_effect_blocks.hpp"

#include <sstream>
#include <stdexcept>

#include "tilth/calibration/effects/effect.hpp"

namespace tilth::calibration::detail {

namespace {
std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}
}  // namespace

solver::EffectBlocks dem_effect_blocks(const SimulationRequest& req, const std::string& sim, const std::string& kind) {
  register_builtin_effects();
  solver::EffectBlocks blocks;
  for (const auto& e : registered_effects()) {
    if (e.solver_part.empty()) continue;
    const solver::EffectPartType* part = solver::find_effect_part(e.solver_part);
    if (!part) throw std::invalid_argument(sim + ": effect '" + e.name + "': no solver part '" + e.solver_part + "'");
    // Where the part cannot act (a tool part in a shear box), the effect has nothing to act on:
    // its parameters are accepted and change nothing, as for any experiment it does not touch.
    if (!part->can_act_in(kind) || !e.acts_in_dem(kind)) continue;
    auto& block = blocks[part->name];
    for (const auto& [ours, theirs] : e.solver_parameters) {
      const auto it = req.parameters.find(ours);
      double v = 0.0;
      if (it != req.parameters.end())
        v = it->second;
      else if (e.constants.count(ours))
        v = e.constants.at(ours);
      else
        continue;  // a parameter left out: the part's neutral value
      const solver::EffectPartParameter& p = part->parameter(theirs);
      if (!(v >= p.lower && v <= p.upper))
        throw std::invalid_argument(sim + ": " + ours + " (solver effects." + part->name + "." + theirs + "): must be in [" +
                                    num(p.lower) + ", " + num(p.upper) + "] " + p.unit + " (got " + num(v) + ")");
      block[theirs] = v;
    }
  }
  return blocks;
}

bool is_effect_input(const std::string& name) {
  register_builtin_effects();
  for (const auto& e : registered_effects()) {
    for (const auto& p : e.parameters)
      if (p.name == name) return true;
    if (e.constants.count(name)) return true;
  }
  return false;
}

}  // namespace tilth::calibration::detail
