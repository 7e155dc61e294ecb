// The registry of effect parts and the generic reading of a scenario's "effects" block (see
// effect_parts.hpp).
#include "tilth/solver/effect_parts.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>

namespace tilth::solver {

namespace {

// The registered part types (a deque: pointers to them stay valid as parts are added), and the
// lock every access takes.
std::deque<EffectPartType>& part_types() {
  static std::deque<EffectPartType> types;
  return types;
}
std::mutex& part_types_mutex() {
  static std::mutex m;
  return m;
}

std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "(none)" : out;
}

std::vector<std::string> part_names() {
  std::vector<std::string> out;
  for (const auto* t : effect_part_types()) out.push_back(t->name);
  return out;
}

[[noreturn]] void fail(const std::string& source, const std::string& field, const std::string& what) {
  throw std::invalid_argument(source + ": " + field + ": " + what);
}

// The part named `name`, checked against the scenario kind.
const EffectPartType& part_for(const std::string& name, const std::string& source, const std::string& kind) {
  const EffectPartType* t = find_effect_part(name);
  const std::string field = "effects." + name;
  if (!t) fail(source, field, "unknown effect part; expected one of: " + joined(part_names()));
  if (!t->can_act_in(kind))
    fail(source, field,
         "cannot act in a " + kind + " scenario (it acts in: " + joined(t->acts_in) + "); parts that act here: " +
             joined(effect_parts_acting_in(kind)));
  return *t;
}

void check_value(const EffectPartType& t, const std::string& param, double v, const std::string& source) {
  const std::string field = "effects." + t.name + "." + param;
  std::vector<std::string> names;
  for (const auto& p : t.parameters) names.push_back(p.name);
  const auto it = std::find_if(t.parameters.begin(), t.parameters.end(), [&](const auto& p) { return p.name == param; });
  if (it == t.parameters.end()) fail(source, field, "unknown parameter; expected one of: " + joined(names));
  if (!(v >= it->lower && v <= it->upper))
    fail(source, field, "must be in [" + num(it->lower) + ", " + num(it->upper) + "] " + it->unit + " (got " + num(v) + ")");
}

// Every declared parameter: the block's value or the default.
EffectValues filled(const EffectPartType& t, const std::map<std::string, double>& block) {
  EffectValues v;
  for (const auto& p : t.parameters) {
    const auto it = block.find(p.name);
    v[p.name] = it != block.end() ? it->second : p.neutral;
  }
  return v;
}

}  // namespace

bool EffectPartType::can_act_in(const std::string& scenario_kind) const {
  return std::find(acts_in.begin(), acts_in.end(), scenario_kind) != acts_in.end();
}

const EffectPartParameter& EffectPartType::parameter(const std::string& pname) const {
  for (const auto& p : parameters)
    if (p.name == pname) return p;
  throw std::invalid_argument("effect part '" + name + "': no parameter '" + pname + "'");
}

void register_effect_part(EffectPartType t) {
  const std::string where = "effect part '" + t.name + "'";
  if (t.name.empty()) throw std::invalid_argument("effect part registration: name is empty");
  if (t.acts_in.empty()) throw std::invalid_argument(where + ": acts_in: expected at least one scenario kind");
  if (!t.make) throw std::invalid_argument(where + ": make: expected a factory");
  std::set<std::string> seen;
  for (const auto& p : t.parameters) {
    if (p.name.empty() || !seen.insert(p.name).second) throw std::invalid_argument(where + ": parameter names must be unique and non-empty");
    if (!(std::isfinite(p.lower) && std::isfinite(p.upper) && p.lower <= p.neutral && p.neutral <= p.upper))
      throw std::invalid_argument(where + ": parameter '" + p.name + "': expected finite lower <= default <= upper");
  }
  for (const auto& [preset, values] : t.presets) {
    if (preset == "off") throw std::invalid_argument(where + ": preset 'off' is reserved (the defaults)");
    for (const auto& [k, v] : values) check_value(t, k, v, where + " preset '" + preset + "'");
  }
  for (const auto& [kind, preset] : t.scenario_defaults)
    if (!t.can_act_in(kind) || !t.presets.count(preset))
      throw std::invalid_argument(where + ": scenario_defaults: '" + kind + "' must be a kind it acts in and '" + preset +
                                  "' one of its presets");
  std::lock_guard<std::mutex> lock(part_types_mutex());
  for (const auto& other : part_types())
    if (other.name == t.name) throw std::invalid_argument(where + ": registered twice");
  part_types().push_back(std::move(t));
}

const EffectPartType* find_effect_part(const std::string& name) {
  register_builtin_effect_parts();
  std::lock_guard<std::mutex> lock(part_types_mutex());
  for (const auto& t : part_types())
    if (t.name == name) return &t;
  return nullptr;
}

std::vector<const EffectPartType*> effect_part_types() {
  register_builtin_effect_parts();
  std::lock_guard<std::mutex> lock(part_types_mutex());
  std::vector<const EffectPartType*> out;
  for (const auto& t : part_types()) out.push_back(&t);
  return out;
}

std::vector<std::string> effect_parts_acting_in(const std::string& scenario_kind) {
  std::vector<std::string> out;
  for (const auto* t : effect_part_types())
    if (t->can_act_in(scenario_kind)) out.push_back(t->name);
  return out;
}

EffectBlocks default_effect_blocks(const std::string& scenario_kind) {
  EffectBlocks blocks;
  for (const auto* t : effect_part_types()) {
    const auto it = t->scenario_defaults.find(scenario_kind);
    if (it == t->scenario_defaults.end()) continue;
    const EffectValues& preset = t->presets.at(it->second);
    blocks[t->name] = std::map<std::string, double>(preset.begin(), preset.end());
  }
  return blocks;
}

EffectBlocks read_effect_blocks(const nlohmann::json& effects, const std::string& source, const std::string& kind,
                                EffectBlocks blocks) {
  if (!effects.is_object()) fail(source, "effects", "expected an object {\"PART\": {\"PARAMETER\": value, ...}}");
  for (const auto& [name, entry] : effects.items()) {
    const EffectPartType& t = part_for(name, source, kind);
    const std::string field = "effects." + name;
    std::map<std::string, double> block;
    if (entry.is_string()) {
      const std::string preset = entry.get<std::string>();
      std::vector<std::string> allowed{"off"};
      for (const auto& [p, v] : t.presets) allowed.push_back("\"" + p + "\"");
      if (preset == "off") {
        blocks.erase(name);
        continue;
      }
      const auto it = t.presets.find(preset);
      if (it == t.presets.end()) fail(source, field, "unknown preset \"" + preset + "\"; expected an object or one of: " + joined(allowed));
      block = it->second;
    } else if (entry.is_object()) {
      for (const auto& [param, value] : entry.items()) {
        if (!value.is_number()) fail(source, field + "." + param, "expected a number");
        check_value(t, param, value.get<double>(), source);
        block[param] = value.get<double>();
      }
    } else {
      fail(source, field, "expected an object of parameters, a preset name or \"off\"");
    }
    blocks[name] = block;
  }
  return blocks;
}

void validate_effect_blocks(const EffectBlocks& blocks, const std::string& source, const std::string& kind) {
  for (const auto& [name, block] : blocks) {
    const EffectPartType& t = part_for(name, source, kind);
    for (const auto& [param, value] : block) check_value(t, param, value, source);
  }
}

EffectSet::EffectSet(const EffectBlocks& blocks, const std::string& source, const std::string& kind) {
  validate_effect_blocks(blocks, source, kind);
  for (const auto* t : effect_part_types()) {
    const auto it = blocks.find(t->name);
    if (it != blocks.end()) parts_.push_back(t->make(filled(*t, it->second)));
  }
}

double EffectSet::dashpot(double speed_m_s) const {
  double c = 0.0;
  for (const auto& p : parts_) c += p->dashpot(speed_m_s);
  return c;
}

void EffectSet::set_bond_model(BondModel& bond, double speed_m_s) const {
  for (const auto& p : parts_) p->set_bond_model(bond, speed_m_s);
}

void EffectSet::set_tool_material(ContactModel& tool) const {
  for (const auto& p : parts_) p->set_tool_material(tool);
}

void EffectSet::add_contact_parts(System& system, const EffectSite& site) const {
  for (const auto& p : parts_) p->add_contact_parts(system, site);
}

double effect_value(const EffectBlocks& blocks, const std::string& part, const std::string& parameter) {
  const EffectPartType* t = find_effect_part(part);
  if (!t) throw std::invalid_argument("effect_value: no effect part '" + part + "'");
  const double fallback = t->parameter(parameter).neutral;
  const auto b = blocks.find(part);
  if (b == blocks.end()) return fallback;
  const auto v = b->second.find(parameter);
  return v == b->second.end() ? fallback : v->second;
}

}  // namespace tilth::solver
