#pragma once
// Measurement spheres (paper §2.5, PFC "measure"; PHYSICS.md §4).
//  - porosity: 1 − (solid volume inside the sphere) / (sphere volume), each ball counted by the
//    exact volume of its intersection with the sphere (a lens of two spheres);
//  - coordination number: mean number of active contacts (touching, or held by an intact bond)
//    per ball whose centre lies inside; ball–ball contacts only (walls are not counted);
//  - sliding fraction: of the contacts whose contact point lies inside, the share that have no
//    bond and |Fs| ≥ 0.999 μ Fn (Fn > 0).
#include <cstddef>

#include "tilth/solver/types.hpp"

namespace tilth::solver {

class System;

struct MeasureSphere {
  Vec3 centre = Vec3::Zero();
  double radius = 0.0;
};

struct MeasureResult {
  double porosity = 0.0;
  double coordination_number = 0.0;
  double sliding_fraction = 0.0;
  double solid_volume = 0.0;        // m^3 inside the sphere
  std::size_t balls_inside = 0;     // centres inside
  std::size_t contacts_inside = 0;  // contact points inside
  std::size_t sliding_contacts = 0;
};

// Volume of a ball (radius r, centre at distance d) inside a sphere of radius R. Exact.
double sphere_intersection_volume(double R, double r, double d);

// Throws std::invalid_argument for a non-positive radius.
MeasureResult measure(const System& system, const MeasureSphere& sphere);

}  // namespace tilth::solver
