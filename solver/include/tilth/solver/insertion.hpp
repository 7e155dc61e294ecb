#pragma once
// Random sequential insertion of non-overlapping balls in a box region, seeded.
#include <cstdint>
#include <vector>

#include "tilth/solver/balls.hpp"

namespace tilth::solver {

struct SizeDistribution {
  enum class Kind { Uniform, Discrete };
  Kind kind = Kind::Uniform;
  double r_min = 0.0, r_max = 0.0;     // Uniform: radius uniform in [r_min, r_max]
  std::vector<double> radii;           // Discrete: radii ...
  std::vector<double> mass_fractions;  // ... and the fraction of the total mass each carries
  static SizeDistribution uniform(double r_min, double r_max);
  static SizeDistribution discrete(std::vector<double> radii, std::vector<double> mass_fractions);
  double largest() const;
  void validate(const std::string& where) const;
};

struct InsertionRegion {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // balls lie entirely inside [lo, hi]
  std::size_t count = 0;
  SizeDistribution sizes;
  double density = 0.0;
  Vec3 velocity = Vec3::Zero();
  std::uint64_t seed = 1;
  // Tries per ball before giving up with an error (the region is too full).
  int max_attempts = 2000;
};

// Appends `count` balls that overlap neither each other nor the balls already present.
// Radii are drawn first (Discrete: each ball picks a size with probability proportional to
// mass_fraction / r^3, i.e. the number fraction that gives the mass fractions) and placed largest
// first. Throws std::runtime_error if a ball cannot be placed. Returns the first new slot.
std::size_t insert_random(Balls& balls, const InsertionRegion& region);

}  // namespace tilth::solver
