#pragma once
// Internal pieces of the soil bin shared by its source files.
#include <string>

#include "tilth/solver/scenarios/soil_bin.hpp"

namespace tilth::solver::detail {

// The ball–ball law of a spec (no damping: settling uses local damping only).
ContactModel soil_bin_ball_law(const SoilBinSpec& s);
// Expected ball volume of a size distribution (uniform: E[r^3]; discrete by mass fractions).
double mean_ball_volume(const SizeDistribution& d);
// Ball count that fills the bin at the target porosity.
std::size_t soil_bin_ball_count(const SoilBinSpec& s);
// Cache key (hex) of everything that determines the settled specimen.
std::string specimen_key(const SoilBinSpec& s);

struct Specimen {
  System sys;            // settled, prepared; walls 0..5 = bin xmin, xmax, ymin, ymax, zmin, lid
  double surface_z = 0;  // median column top of the settled soil
  bool from_cache = false;
  double wall_s = 0;
};
// Grows, settles (or loads from spec.cache_dir) the cohesionless specimen of a spec.
void build_specimen(const SoilBinSpec& s, Specimen& out);
// Median over x-y columns (2 r_max wide) of the highest ball top.
double soil_surface_height(const System& sys, double length, double width);

}  // namespace tilth::solver::detail
