#pragma once
// Units a user's measurements may come in, and the factor that turns each into the canonical SI
// unit of the names table (names.hpp): kN → N, kPa → Pa, mm → m, km/h → m/s, % → -. Only units of
// the same dimension convert; a unit of another dimension is refused, so a force column labelled
// kPa is an error rather than a silent factor. Unit strings are compared after normalise_unit().
#include <optional>
#include <string>
#include <vector>

namespace tilth::calibration {

// value_SI = value · multiply / divide. One of the two is 1, so a power-of-ten factor costs one
// correctly rounded operation: 3 mm becomes 3/1000 = 0.003 exactly as written, not 3·0.001.
struct UnitFactor {
  double multiply = 1.0;
  double divide = 1.0;
  double to_si(double x) const { return x * multiply / divide; }
};

// The factor from `unit` to `canonical` (a unit as canonical_unit() returns it), or nullopt when
// `unit` is not a unit of that quantity.
std::optional<UnitFactor> conversion_to(const std::string& canonical, const std::string& unit);
// The units accepted for `canonical`, canonical first (for messages); {canonical} if it has no others.
std::vector<std::string> units_convertible_to(const std::string& canonical);
// The canonical unit whose family holds `unit` ("kPa" → "Pa"), or nullopt for an unknown unit.
std::optional<std::string> canonical_of_unit(const std::string& unit);

}  // namespace tilth::calibration
