#pragma once
// Extension point for ball–ball interactions beyond the linear contact (parallel bonds, rolling
// resistance, capillary bridges...). See docs/solver.md, "How to extend".
//
// A part is called once per force evaluation (one virtual call per step, never per contact) after
// the linear contact law has updated every pair, and loops over the pairs itself with
// System::parallel_for_pairs, adding forces/torques into the ForceSink. A part that is not added
// to the System costs nothing.
#include <string>

#include "tilth/solver/force_sink.hpp"

namespace tilth::solver {

class System;

class ContactPart {
 public:
  virtual ~ContactPart() = default;
  virtual std::string name() const = 0;
  // Called once when the part is added: register per-pair fields (System::pairs().add_field).
  virtual void attach(System& system) { (void)system; }
  // Largest gap (m) beyond touching at which this part acts (e.g. capillary rupture distance).
  // The neighbour list keeps every pair within R1 + R2 + max(range) + skin.
  virtual double interaction_range(const System& system) const {
    (void)system;
    return 0.0;
  }
  // Extra stiffness (N/m) a ball's contact may carry through this part, for the time-step estimate.
  virtual double extra_stiffness(const System& system, std::size_t ball) const {
    (void)system;
    (void)ball;
    return 0.0;
  }
  // Adds this part's forces. Runs after the linear law: PairList::fn / fs / flags are current.
  virtual void add_forces(System& system, ForceSink& sink) = 0;
};

}  // namespace tilth::solver
