#pragma once
// The project-wide names (parameters, covariates, observables) with their
// canonical SI units. Data sets and jobs are checked against these tables, so a typo or a unit
// mismatch is caught before any simulation runs.
#include <optional>
#include <string>
#include <vector>

namespace tilth::calibration {

enum class NameKind { parameter, covariate, observable };

// Canonical unit of a known name ("Pa", "m/s", "-" for dimensionless), or nullopt if unknown.
std::optional<std::string> canonical_unit(NameKind kind, const std::string& name);
bool is_known(NameKind kind, const std::string& name);
std::vector<std::string> known_names(NameKind kind);

// Extra parameter names (e.g. a test model's or a new effect's) can be declared at run time.
// Call before loading jobs that use them. Thread-safe.
void register_parameter_name(const std::string& name, const std::string& unit);

// Normalises a unit string so that "N s/m", "N·s/m" and "Ns/m" compare equal; "", "1" and "-"
// all mean dimensionless; "kg/m³", "kg/m^3" and "kg/m3" are equal.
std::string normalise_unit(const std::string& unit);

}  // namespace tilth::calibration
