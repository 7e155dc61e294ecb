// The unit families of the observables and covariates (names.cpp): each canonical SI unit with
// the laboratory units that convert to it. A unit belongs to one family only, which is what lets
// a message say "kPa is a unit of Pa" when a force column is labelled with it.
#include "tilth/calibration/data/unit_conversion.hpp"

#include <utility>

#include "tilth/calibration/data/names.hpp"

namespace tilth::calibration {

namespace {

struct Family {
  std::string canonical;                                   // as canonical_unit() writes it
  std::vector<std::pair<std::string, UnitFactor>> units;   // normalised spelling → factor to SI
};

// Spellings as normalise_unit() leaves them (no spaces, "²" → "2").
const std::vector<Family>& families() {
  static const std::vector<Family> all = {
      {"N", {{"N", {}}, {"mN", {1.0, 1e3}}, {"kN", {1e3, 1.0}}}},
      {"Pa",
       {{"Pa", {}}, {"N/m2", {}}, {"kPa", {1e3, 1.0}}, {"kN/m2", {1e3, 1.0}}, {"MPa", {1e6, 1.0}},
        {"GPa", {1e9, 1.0}}, {"bar", {1e5, 1.0}}}},
      {"m", {{"m", {}}, {"mm", {1.0, 1e3}}, {"cm", {1.0, 1e2}}}},
      {"m/s", {{"m/s", {}}, {"km/h", {1.0, 3.6}}, {"mm/s", {1.0, 1e3}}, {"cm/s", {1.0, 1e2}}}},
      {"Pa/m", {{"Pa/m", {}}, {"N/m3", {}}, {"kPa/m", {1e3, 1.0}}, {"kPa/mm", {1e6, 1.0}}, {"MPa/m", {1e6, 1.0}}}},
      {"-", {{"-", {}}, {"%", {1.0, 1e2}}}},
  };
  return all;
}

const Family* family_of_canonical(const std::string& canonical) {
  for (const auto& f : families())
    if (f.canonical == canonical) return &f;
  return nullptr;
}

}  // namespace

std::optional<UnitFactor> conversion_to(const std::string& canonical, const std::string& unit) {
  const std::string u = normalise_unit(unit);
  const Family* f = family_of_canonical(canonical);
  if (!f) return u == canonical ? std::optional<UnitFactor>(UnitFactor{}) : std::nullopt;
  for (const auto& [spelling, factor] : f->units)
    if (spelling == u) return factor;
  return std::nullopt;
}

std::vector<std::string> units_convertible_to(const std::string& canonical) {
  const Family* f = family_of_canonical(canonical);
  if (!f) return {canonical};
  std::vector<std::string> out;
  for (const auto& [spelling, factor] : f->units) out.push_back(spelling);
  return out;
}

std::optional<std::string> canonical_of_unit(const std::string& unit) {
  const std::string u = normalise_unit(unit);
  for (const auto& f : families())
    for (const auto& [spelling, factor] : f.units)
      if (spelling == u) return f.canonical;
  return std::nullopt;
}

}  // namespace tilth::calibration
