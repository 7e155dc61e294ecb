#include "tilth/calibration/data/names.hpp"

#include <map>
#include <mutex>

namespace tilth::calibration {

namespace {
using Table = std::map<std::string, std::string>;

// Canonical units as normalise_unit() writes them.
const Table& covariate_table() {
  static const Table t = {{"speed_m_s", "m/s"}, {"depth_m", "m"},           {"normal_stress_Pa", "Pa"},
                          {"displacement_m", "m"}, {"confining_Pa", "Pa"}, {"axial_strain", "-"}};
  return t;
}
const Table& observable_table() {
  static const Table t = {{"draft_N", "N"},           {"vertical_N", "N"},          {"peak_shear_Pa", "Pa"},
                          {"residual_shear_Pa", "Pa"}, {"shear_stress_Pa", "Pa"},    {"peak_deviator_Pa", "Pa"},
                          {"deviator_Pa", "Pa"},       {"young_modulus_Pa", "Pa"},   {"poisson_ratio", "-"},
                          {"bonds_broken_fraction", "-"}, {"porosity", "-"},       {"coordination_number", "-"},
                          {"sliding_fraction", "-"}, {"fill_height_m", "m"},
                          // Beyond NAMES.md: dem.shear_box's pre-peak stiffness and peak position. The
                          // peak alone barely moves with E_c; the stiffness is what identifies it.
                          {"shear_stiffness_Pa_m", "Pa/m"}, {"peak_displacement_m", "m"}};
  return t;
}

struct ParameterTable {
  std::mutex mutex;
  Table names = {
      {"E_c", "Pa"},          {"kappa", "-"},          {"mu", "-"},
      {"kn", "N/m"},          {"ks", "N/m"},  // fixed linear springs (dem.soil_bin) instead of E_c
      {"pb_sigma", "Pa"},     {"pb_tau", "Pa"},        {"pb_lambda", "-"},
      {"pb_kn", "Pa/m"},      {"pb_ks", "Pa/m"},       {"porosity", "-"},
      {"density", "kg/m3"},   {"phi_deg", "deg"},      {"delta_deg", "deg"},
      {"cohesion_Pa", "Pa"},  {"adhesion_Pa", "Pa"},   {"gamma_kg_m3", "kg/m3"},
      {"surcharge_Pa", "Pa"}, {"damping_c0", "Ns/m"},  {"damping_c1", "Ns2/m2"},
      {"damping_c", "Ns/m"},  {"rolling_mu_r", "-"},   {"capillary_water", "-"},
      {"capillary_surface_tension", "N/m"}, {"capillary_grain_radius_m", "m"},            {"tool_mu_ratio", "-"}};
};
ParameterTable& parameter_table() {
  static ParameterTable t;
  return t;
}
}  // namespace

std::string normalise_unit(const std::string& unit) {
  std::string out;
  for (std::size_t i = 0; i < unit.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(unit[i]);
    if (c == ' ' || c == '*' || c == '^' || c == '.') continue;
    // UTF-8: "·" (C2 B7), "²" (C2 B2), "³" (C2 B3), "°" (C2 B0)
    if (c == 0xC2 && i + 1 < unit.size()) {
      const unsigned char d = static_cast<unsigned char>(unit[i + 1]);
      ++i;
      if (d == 0xB2) out += '2';
      else if (d == 0xB3) out += '3';
      else if (d == 0xB0) out += "deg";
      continue;  // "·" and anything else in this block are separators
    }
    out += static_cast<char>(c);
  }
  if (out.empty() || out == "1" || out == "-" || out == "none" || out == "dimensionless") return "-";
  if (out == "degree" || out == "degrees") return "deg";
  // Ns²/m is how NAMES.md writes the slope of c(v) (N s/m per m/s = N s²/m²); accept both forms.
  if (out == "Ns2/m") return "Ns2/m2";
  return out;
}

std::optional<std::string> canonical_unit(NameKind kind, const std::string& name) {
  if (kind == NameKind::parameter) {
    auto& t = parameter_table();
    std::lock_guard lock(t.mutex);
    auto it = t.names.find(name);
    if (it == t.names.end()) return std::nullopt;
    return it->second;
  }
  const Table& t = kind == NameKind::covariate ? covariate_table() : observable_table();
  auto it = t.find(name);
  if (it == t.end()) return std::nullopt;
  return it->second;
}

bool is_known(NameKind kind, const std::string& name) { return canonical_unit(kind, name).has_value(); }

std::vector<std::string> known_names(NameKind kind) {
  std::vector<std::string> out;
  if (kind == NameKind::parameter) {
    auto& t = parameter_table();
    std::lock_guard lock(t.mutex);
    for (const auto& [n, u] : t.names) out.push_back(n);
    return out;
  }
  for (const auto& [n, u] : (kind == NameKind::covariate ? covariate_table() : observable_table())) out.push_back(n);
  return out;
}

void register_parameter_name(const std::string& name, const std::string& unit) {
  auto& t = parameter_table();
  std::lock_guard lock(t.mutex);
  t.names[name] = normalise_unit(unit);
}

}  // namespace tilth::calibration
