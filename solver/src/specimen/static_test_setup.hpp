#pragma once
// Set-up steps shared by the shear box and the triaxial test (defined in scenarios/static_test.cpp).
#include <cstddef>

#include "tilth/solver/bond.hpp"
#include "tilth/solver/scenarios/static_test.hpp"
#include "tilth/solver/specimen.hpp"
#include "tilth/solver/system.hpp"

namespace tilth::solver::detail {

// The specimen of a test: container [0, hi], the given radii, the test's porosity, density, method,
// seed and cache; generated single-threaded with the table's modulus E_gen.
SpecimenSpec static_specimen_spec(const StaticTestSpec& sp, const Vec3& hi, double r_min, double r_max, double E_gen);
// Sets the test's ball–ball law (E_c, κ, μ, dashpot c) on the system; returns the wall law
// (frictionless, undamped).
ContactModel set_test_contact_law(System& s, const StaticTestSpec& sp, double c);
// Adds the ball–ball ContactParts of the spec's effects (built once by the test as `effects`);
// call before the first prepare().
void add_contact_effects(System& s, const StaticTestSpec& sp, const EffectSet& effects);
// After consolidation: installs the bonds (damped with c, changed by the effects at the loading
// speed) or, unbonded, only switches local damping off. Returns the bond part (nullptr unbonded)
// and the number of bonds installed.
BondPart* start_loading(System& s, const StaticTestSpec& sp, double c, const EffectSet& effects, double speed,
                        std::size_t& bonds_installed);
double broken_fraction(const BondPart* bonds);
double mean_radius(const System& s);

}  // namespace tilth::solver::detail
