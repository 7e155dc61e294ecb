#pragma once
// Registry of effect parts: the physical effects a scenario can switch on by name, each built
// from its own parameter block ("effects": {"NAME": {"PARAM": value, ...}} in a scenario file).
//
// A part type declares its parameters (name, unit, bounds, the value a block that leaves it out
// takes), the scenarios it can act in, optional named presets ("paper"), and a factory. Scenarios
// read the block generically (read_effect_blocks), then, once during set-up and never in the
// step loop, ask the built parts for what they change: the dashpot of every contact, wall and
// bond at the loading speed, the bonds' model at that speed, the tool's contact material, and
// the ball–ball ContactParts to add. A
// part that is off adds nothing, so it costs nothing in the hot loop.
//
// Adding one: a source file in solver/src/effects/ defining `void register_NAME_part()` that
// calls register_effect_part(...), and one line in register_builtin_effect_parts()
// (solver/src/effects/builtin_parts.cpp). See docs/effects.md, "Adding a fifth effect".
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/solver/bond.hpp"
#include "tilth/solver/contact_model.hpp"

namespace tilth::solver {

class System;

// A scenario's effect blocks: part name → parameter → value (a parameter left out takes the
// part's default). Parts are applied in registration order, whatever the map's order.
using EffectBlocks = std::map<std::string, std::map<std::string, double>>;

struct EffectPartParameter {
  std::string name;   // as written in the part's block
  std::string unit;   // SI
  double lower = 0.0, upper = 0.0;  // the values the law is valid for (inclusive)
  double neutral = 0.0;             // the value a block that leaves it out takes
  std::string meaning;
};

// What a scenario knows when it asks a part for its contact parts.
struct EffectSite {
  double porosity = 0.4;  // of the specimen as it is loaded (a generic scenario's "porosity")
};

// A part built from its block. Every hook has a neutral default (the part changes nothing there).
class EffectPart {
 public:
  virtual ~EffectPart() = default;
  // Absolute dashpot [Ns/m] this part puts in parallel with every contact, wall contact and bond
  // at the scenario's loading speed (tool speed in the soil bin).
  virtual double dashpot(double speed_m_s) const {
    (void)speed_m_s;
    return 0.0;
  }
  // Changes the parallel bonds' model at the loading speed, before they are installed (only
  // called when the scenario is bonded).
  virtual void set_bond_model(BondModel& bond, double speed_m_s) const {
    (void)bond;
    (void)speed_m_s;
  }
  // Changes the tool wall's contact material (only called in scenarios with a tool).
  virtual void set_tool_material(ContactModel& tool) const { (void)tool; }
  // Adds the ball–ball ContactParts the effect needs (none when it is off).
  virtual void add_contact_parts(System& system, const EffectSite& site) const {
    (void)system;
    (void)site;
  }
};

using EffectValues = std::map<std::string, double>;  // every declared parameter, defaults filled in

struct EffectPartType {
  std::string name;
  std::string description;
  std::vector<EffectPartParameter> parameters;
  std::vector<std::string> acts_in;  // scenario kinds: "soil_bin", "shear_box", "triaxial", "generic"
  std::map<std::string, EffectValues> presets;  // a block may be a preset's name (or "off")
  // Scenario kind -> preset that a scenario of that kind starts with when its file names no
  // block for this part (the paper's soil bin is damped by its line); "off" in a file removes it.
  std::map<std::string, std::string> scenario_defaults;
  std::function<std::unique_ptr<EffectPart>(const EffectValues&)> make;

  bool can_act_in(const std::string& scenario_kind) const;
  const EffectPartParameter& parameter(const std::string& name) const;  // throws if absent
};

// Validates (unique names, bounds containing the default, at least one scenario) and adds.
void register_effect_part(EffectPartType type);
// Registers the shipped parts (idempotent, thread-safe).
void register_builtin_effect_parts();
const EffectPartType* find_effect_part(const std::string& name);  // nullptr if absent
std::vector<const EffectPartType*> effect_part_types();            // registration order
std::vector<std::string> effect_parts_acting_in(const std::string& scenario_kind);
// The blocks a scenario of `scenario_kind` starts with: every part's scenario_defaults preset there.
EffectBlocks default_effect_blocks(const std::string& scenario_kind);

// Reads a scenario's "effects" object. Each entry is a parameter object, a preset name, or "off"
// (the part's defaults, i.e. the effect removed). Entries replace the same part's block in
// `defaults`. Errors name `source`, the field (effects.NAME.PARAM) and the allowed values: an
// unknown part, a part that cannot act in `scenario_kind`, an unknown parameter, a value outside
// the bounds.
EffectBlocks read_effect_blocks(const nlohmann::json& effects, const std::string& source, const std::string& scenario_kind,
                                EffectBlocks defaults = {});
// The same checks for blocks built in code (e.g. by a calibration simulator).
void validate_effect_blocks(const EffectBlocks& blocks, const std::string& source, const std::string& scenario_kind);

// The parts of a set of blocks, built once during a scenario's set-up.
class EffectSet {
 public:
  EffectSet(const EffectBlocks& blocks, const std::string& source, const std::string& scenario_kind);
  double dashpot(double speed_m_s) const;  // sum of the parts' dashpots (parallel dashpots add)
  void set_bond_model(BondModel& bond, double speed_m_s) const;
  void set_tool_material(ContactModel& tool) const;
  void add_contact_parts(System& system, const EffectSite& site) const;

 private:
  std::vector<std::unique_ptr<EffectPart>> parts_;  // registration order
};

// A block's value of one parameter, or the part's default (for reports and tests).
double effect_value(const EffectBlocks& blocks, const std::string& part, const std::string& parameter);

}  // namespace tilth::solver
