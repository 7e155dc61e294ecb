// Specimen generation: target porosity, equilibrium criterion, cache reuse, bond installation and
// checkpoints of bonded specimens, and the errors of bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "scratch_dir.hpp"
#include "tilth/solver/checkpoint.hpp"
#include "tilth/solver/measure.hpp"
#include "tilth/solver/specimen.hpp"

using namespace tilth::solver;

namespace {

SpecimenSpec small_spec(const std::string& cache = "") {
  SpecimenSpec s;
  s.lo = Vec3::Zero();
  s.hi = Vec3(0.1, 0.1, 0.1);
  s.r_min = 0.008;
  s.r_max = 0.010;
  s.porosity = 0.40;
  s.density = 2000.0;
  s.E_gen = 1e6;
  s.seed = 3;
  s.cache_dir = cache;
  return s;
}

std::string fresh_dir(const std::string& name) {
  const auto d = tilth::testing_support::scratch_path("specimen_" + name);
  std::filesystem::remove_all(d);
  return d.string();
}

template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SpecimenGeneration, ReachesTargetPorosityInEquilibriumAndIsReusedFromCache) {
  const std::string dir = fresh_dir("cache");
  const SpecimenSpec spec = small_spec(dir);
  Specimen a = make_specimen(spec);
  EXPECT_FALSE(a.from_cache);
  EXPECT_LT(a.unbalanced_ratio, spec.equilibrium_ratio);
  double solid = 0.0;
  for (double r : a.system.balls.r) solid += 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(1.0 - solid / 1e-3, spec.porosity, 1e-12) << "nominal porosity hit exactly";
  EXPECT_NEAR(a.measured_porosity, spec.porosity, 0.08) << "central sphere: denser than the box average (wall layers)";
  EXPECT_LT(a.mean_overlap, spec.max_mean_overlap);
  EXPECT_GT(a.system.balls.size(), 150u);
  for (double r : a.system.balls.r) {
    EXPECT_GT(r, 0.99 * spec.r_min);
    EXPECT_LT(r, 1.01 * spec.r_max);
  }
  ASSERT_TRUE(std::filesystem::exists(a.cache_file));
  Specimen b = make_specimen(spec);
  EXPECT_TRUE(b.from_cache);
  EXPECT_EQ(a.hash, b.hash);
  ASSERT_EQ(a.system.balls.size(), b.system.balls.size());
  for (std::size_t i = 0; i < a.system.balls.size(); ++i) EXPECT_EQ(a.system.balls.x[i], b.system.balls.x[i]);
  // Another seed is another packing, another file.
  SpecimenSpec other = spec;
  other.seed = 4;
  EXPECT_NE(specimen_hash(other), a.hash);
}

TEST(SpecimenGeneration, PouredSpecimenSettlesInsideTheContainerInEquilibriumAndIsCached) {
  const std::string dir = fresh_dir("pour");
  SpecimenSpec spec = small_spec(dir);
  spec.method = "pour";
  Specimen a = make_specimen(spec);
  EXPECT_FALSE(a.from_cache);
  EXPECT_LT(a.unbalanced_ratio, spec.equilibrium_ratio) << "stated criterion: mean unbalanced force ratio";
  double solid = 0.0, top = 0.0;
  for (std::size_t i = 0; i < a.system.balls.size(); ++i) {
    const double r = a.system.balls.r[i];
    solid += 4.0 / 3.0 * kPi * r * r * r;
    top = std::max(top, a.system.balls.x[i].z() + r);
    EXPECT_GT(r, 0.98 * spec.r_min);
    EXPECT_LT(r, 1.02 * spec.r_max);
  }
  EXPECT_NEAR(1.0 - solid / 1e-3, spec.porosity, 1e-12) << "nominal porosity exact";
  // The lid closed the container: every ball lies inside it (overlap with the lid allowed).
  EXPECT_LT(top, spec.hi.z() + 0.5 * spec.r_min);
  EXPECT_GT(top, 0.8 * spec.hi.z()) << "the pour fills the container";
  EXPECT_NEAR(a.measured_porosity, spec.porosity, 0.08);
  // Same balls and seed, other method: another packing and another cache file; grown hashes are
  // unchanged by the method field.
  SpecimenSpec grown = spec;
  grown.method = "grow";
  EXPECT_NE(specimen_hash(grown), a.hash);
  Specimen b = make_specimen(spec);
  EXPECT_TRUE(b.from_cache);
  ASSERT_EQ(a.system.balls.size(), b.system.balls.size());
  for (std::size_t i = 0; i < a.system.balls.size(); ++i) EXPECT_EQ(a.system.balls.x[i], b.system.balls.x[i]);
  // A pour that cannot settle within the step limit is an error, not a silent result.
  SpecimenSpec hurried = small_spec();
  hurried.method = "pour";
  hurried.max_steps = 300;
  EXPECT_NE(error_of([&] { make_specimen(hurried); }).find("no equilibrium within the step limit max_steps = 300"),
            std::string::npos);
  hurried.method = "drop";
  EXPECT_NE(error_of([&] { make_specimen(hurried); }).find("specimen.method"), std::string::npos);
}

TEST(SpecimenGeneration, BondedSpecimenCheckpointContinuesBitIdentically) {
  Specimen sp = make_specimen(small_spec());
  BondModel bm;
  bm.kn = 2e6;
  bm.ks = 1e6;
  bm.sigma_c = 2e4;
  bm.tau_c = 1e4;
  bm.lambda = 0.5;
  System& s = sp.system;
  BondPart& bonds = install_bonds(s, bm);
  EXPECT_GT(bonds.installed(), s.balls.size()) << "about half the coordination number per ball";
  EXPECT_EQ(s.options.local_damping, 0.0);
  const MeasureResult m = measure(s, MeasureSphere{Vec3(0.05, 0.05, 0.04), 0.035});
  EXPECT_GT(m.coordination_number, 3.0);
  EXPECT_EQ(m.sliding_fraction, 0.0) << "bonded or frictionless-at-rest contacts do not slide";
  // Squeeze the box: bonds carry load and some break; checkpoint midway and compare.
  s.walls.back().velocity = Vec3(0.0, 0.0, -0.05);
  s.run(300);
  const std::string file = (tilth::testing_support::scratch_dir("bonded") / "bonded.h5").string();
  save_checkpoint(s, file);
  s.run(700);
  System t;
  t.add_part(std::make_unique<BondPart>(bm));
  load_checkpoint(t, file);
  t.run(700);
  ASSERT_EQ(s.balls.size(), t.balls.size());
  for (std::size_t i = 0; i < s.balls.size(); ++i) ASSERT_EQ(s.balls.x[i], t.balls.x[i]) << "ball slot " << i;
  EXPECT_EQ(bonds.active(s), find_bond_part(t)->active(t));
}

TEST(SpecimenGeneration, BadInputGivesClearErrors) {
  SpecimenSpec s = small_spec();
  s.porosity = 1.2;
  EXPECT_NE(error_of([&] { make_specimen(s); }).find("specimen.porosity"), std::string::npos);
  s.porosity = 0.0;
  EXPECT_NE(error_of([&] { make_specimen(s); }).find("(0, 1)"), std::string::npos);
  s = small_spec();
  s.hi = Vec3(0.1, 0.015, 0.1);
  EXPECT_NE(error_of([&] { make_specimen(s); }).find("smaller than the largest ball"), std::string::npos);
  s = small_spec();
  s.porosity = 0.2;  // far denser than random close packing
  EXPECT_NE(error_of([&] { make_specimen(s); }).find("unreachable"), std::string::npos);
  s = small_spec();
  s.porosity = 0.7;  // far looser than a packing under gravity
  EXPECT_NE(error_of([&] { make_specimen(s); }).find("unreachable"), std::string::npos);
  s = small_spec();
  s.max_steps = 100;
  s.growth_steps = 40;
  EXPECT_NE(error_of([&] { make_specimen(s); }).find("max_steps = 100"), std::string::npos);
  BondModel bm;
  bm.kn = 1e6;
  bm.ks = 1e6;
  bm.sigma_c = 1e4;
  bm.tau_c = -1.0;
  EXPECT_NE(error_of([&] { BondPart p(bm); }).find("pb_tau"), std::string::npos);
}
