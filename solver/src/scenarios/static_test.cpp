// The checks and set-up steps the shear box and the triaxial test share (static_test.hpp and
// specimen/static_test_setup.hpp).
#include "tilth/solver/scenarios/static_test.hpp"

#include <algorithm>
#include <memory>
#include <stdexcept>

#include "../specimen/static_test_setup.hpp"

namespace tilth::solver {

BondModel StaticTestSpec::per_area_bond(double kn, double ks, double sigma_c, double tau_c, double lambda) {
  BondModel b;
  b.kn = kn;
  b.ks = ks;
  b.sigma_c = sigma_c;
  b.tau_c = tau_c;
  b.lambda = lambda;
  return b;
}

void StaticTestSpec::validate_common(const std::string& prefix) const {
  auto bad = [&](const std::string& field, const std::string& what) {
    throw std::invalid_argument(prefix + "." + field + ": " + what);
  };
  if (fidelity != "reduced" && fidelity != "paper") bad("fidelity", "expected \"reduced\" or \"paper\" (got \"" + fidelity + "\")");
  if (!(E_c > 0.0)) bad("E_c", "must be > 0 Pa");
  if (!(kappa > 0.0)) bad("kappa", "must be > 0");
  if (!(mu >= 0.0)) bad("mu", "must be >= 0");
  if (!(porosity > 0.0 && porosity < 1.0)) bad("porosity", "must lie in (0, 1)");
  if (!(density >= 0.0)) bad("density", "must be > 0 kg/m^3 (0 = from the bulk density)");
  if (specimen_method != "grow" && specimen_method != "pour")
    bad("specimen_method", "expected \"grow\" or \"pour\" (got \"" + specimen_method + "\")");
  if (consolidation_steps <= 0) bad("consolidation_steps", "must be > 0");
  if (sample_every <= 0) bad("sample_every", "must be > 0");
  if (bonded) bond.validate(prefix + ".bond");
  validate_effect_blocks(effects, prefix, prefix);
}

namespace detail {

SpecimenSpec static_specimen_spec(const StaticTestSpec& sp, const Vec3& hi, double r_min, double r_max, double E_gen) {
  SpecimenSpec ss;
  ss.lo = Vec3::Zero();
  ss.hi = hi;
  ss.r_min = r_min;
  ss.r_max = r_max;
  ss.porosity = sp.porosity;
  ss.density = sp.ball_density();
  ss.E_gen = E_gen;  // the table's E_c, fixed: the packing does not change with the fitted E_c
  ss.method = sp.specimen_method;
  ss.seed = sp.seed;
  ss.threads = 1;  // one packing per seed whatever the thread count of the test (common random numbers)
  ss.cache_dir = sp.cache_dir;
  return ss;
}


ContactModel set_test_contact_law(System& s, const StaticTestSpec& sp, double c) {
  s.contact = ContactModel{};
  s.contact.stiffness = StiffnessMode::Deformability;
  s.contact.E = sp.E_c;
  s.contact.kappa = sp.kappa;
  s.contact.mu = sp.mu;
  if (c > 0.0) {
    s.contact.damping = DampingMode::Absolute;
    s.contact.cn = s.contact.cs = c;
  }
  ContactModel wall = s.contact;
  wall.mu = 0.0;  // smooth walls (steel box, platens, membranes)
  wall.damping = DampingMode::None;
  return wall;
}

void add_contact_effects(System& s, const StaticTestSpec& sp, const EffectSet& effects) {
  EffectSite site;
  site.porosity = sp.porosity;  // the specimen is made at this porosity
  effects.add_contact_parts(s, site);
}

BondPart* start_loading(System& s, const StaticTestSpec& sp, double c, const EffectSet& effects, double speed,
                        std::size_t& bonds_installed) {
  bonds_installed = 0;
  if (!sp.bonded) {
    s.options.local_damping = 0.0;
    s.prepare();
    return nullptr;
  }
  BondModel bm = sp.bond;
  if (c > 0.0) {  // the damping line acts in bonds as in contacts
    bm.damping = DampingMode::Absolute;
    bm.cn = bm.cs = c;
  }
  effects.set_bond_model(bm, speed);
  BondPart* part = &install_bonds(s, bm);
  bonds_installed = part->installed();
  return part;
}

double broken_fraction(const BondPart* bonds) {
  return bonds && bonds->installed() ? static_cast<double>(bonds->broken()) / static_cast<double>(bonds->installed()) : 0.0;
}

double mean_radius(const System& s) {
  double rsum = 0.0;
  for (double r : s.balls.r) rsum += r;
  return rsum / static_cast<double>(s.balls.size());
}

}  // namespace detail

}  // namespace tilth::solver
