#pragma once
// Parameters of the linear contact law (PHYSICS.md §1, §3) for ball–ball or ball–wall contacts.
// The law is composed of parts; the mode enums below select them once per force evaluation
// (a template instantiation each), so a part that is off costs nothing per contact.
#include <string>

namespace tilth::solver {

enum class StiffnessMode {
  Fixed,          // kn, ks given in N/m for every contact
  Deformability,  // kn = A E*/L with A = pi min(R1,R2)^2, L = R1+R2 (wall: L = R), ks = kn/kappa
};
enum class DampingMode {
  None,
  Absolute,       // dashpot c_n, c_s in Ns/m (the paper's c)
  CriticalRatio,  // c = 2 beta sqrt(m* k), per contact
};

struct ContactModel {
  StiffnessMode stiffness = StiffnessMode::Fixed;
  double kn = 0.0;     // N/m   (Fixed)
  double ks = 0.0;     // N/m   (Fixed)
  double E = 0.0;      // Pa    (Deformability), E* of PFC's deformability method
  double kappa = 2.0;  // kn/ks (Deformability)
  double mu = 0.0;     // Coulomb friction coefficient
  DampingMode damping = DampingMode::None;
  double cn = 0.0, cs = 0.0;          // Ns/m (Absolute)
  double beta_n = 0.0, beta_s = 0.0;  // critical ratios (CriticalRatio)
  // true: the total normal force (spring + dashpot) is clamped at >= 0 (LIGGGHTS "limitForce on").
  // false: the dashpot may pull while the balls overlap (PFC's full dashpot, the closed forms of
  // PHYSICS §3 / §5 assume this).
  bool tension_cutoff = false;

  // Stiffness of a contact between radii r1 and r2 (r2 <= 0: a rigid wall, L = r1).
  double normal_stiffness(double r1, double r2) const;
  double shear_stiffness(double r1, double r2) const;
  // Largest normal stiffness a ball of radius r can see from this law (equal partner or wall).
  double max_normal_stiffness(double r, bool wall) const;
  // Throws std::invalid_argument naming `where`.field for non-positive stiffness etc.
  void validate(const std::string& where) const;
};

// PHYSICS §1 deformability conversion: kn = pi min(R1,R2)^2 E / (R1+R2).
double deformability_kn(double E, double r1, double r2);
// Critical damping ratio that gives restitution e for a linear spring: e = exp(-pi b/sqrt(1-b^2)).
double damping_ratio_for_restitution(double e);
// Sets an absolute dashpot c_n = c_s = c on a law (c = 0: DampingMode::None, no dashpot at all).
void set_absolute_damping(ContactModel& law, double c);

}  // namespace tilth::solver
