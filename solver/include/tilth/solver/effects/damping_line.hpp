#pragma once
// Effect `damping_line` (NAMES.md): viscous damping whose coefficient follows the tillage speed v
// of the scenario, c(v) = max(0, c0 + c1 v) [Ns/m], applied as absolute dashpots c_n = c_s = c(v)
// in every ball–ball contact, every ball–wall contact of the chosen walls and (through the bond
// part's own dashpot) every parallel bond. The paper's fitted line (eq. 6, section 3.9) is
// c0 = 31.5 Ns/m, c1 = -13.6 Ns^2/m; it reaches zero at 2.32 m/s and is clamped there.
//
// Off (c(v) = 0) means DampingMode::None: the contact loop is instantiated without a dashpot, so
// the effect costs nothing when it is off.
#include <vector>

#include "tilth/solver/contact_model.hpp"

namespace tilth::solver {

class System;

struct DampingLine {
  double c0 = 0.0;  // [Ns/m]
  double c1 = 0.0;  // [Ns^2/m]
  // The paper's law (section 3.9): c(v) = 31.5 - 13.6 v.
  static DampingLine paper() { return {31.5, -13.6}; }
  // c(v) = max(0, c0 + c1 v).
  double at(double speed_m_s) const;
  bool off_at(double speed_m_s) const { return !(at(speed_m_s) > 0.0); }
};

// Applies c(v) to the ball–ball law and to the materials of the walls listed (indices into
// System::walls). Call before System::prepare() (the time step accounts for the dashpot).
void apply_damping_line(System& sys, const DampingLine& line, double speed_m_s, const std::vector<std::size_t>& walls);

}  // namespace tilth::solver
