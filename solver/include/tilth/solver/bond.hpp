#pragma once
// Parallel bond (Potyondy & Cundall 2004; PFC pb_*), PHYSICS.md §2, as a ContactPart.
//
// A bond is a cylinder of radius R̄ = λ̄ min(R1, R2) glued between two balls, acting in parallel
// with the linear contact. It carries an incremental normal force F̄n (compression positive), a
// shear force F̄s, a twist moment and a bending moment; it breaks for good when the peripheral
// stress reaches the tensile or shear strength, after which the pair is an ordinary contact.
//
// State lives in the pair list's extra fields ("pbond" even, "pbond_vec" odd), so it survives
// neighbour rebuilds, re-sorts and checkpoints. Bonded pairs are flagged kPersistent so they stay
// in the list when the balls drift apart. The part is only added to a System that has bonds, and
// its force loop runs over the list of bonded pairs only: a run without bonds pays nothing.
#include <cstdint>
#include <string>
#include <vector>

#include "tilth/solver/contact_model.hpp"
#include "tilth/solver/contact_part.hpp"
#include "tilth/solver/types.hpp"

namespace tilth::solver {

class System;

struct BondModel {
  enum class Stiffness { PerArea, Modulus };
  Stiffness stiffness = Stiffness::PerArea;
  double kn = 0.0;         // k̄n [Pa/m] (PerArea)
  double ks = 0.0;         // k̄s [Pa/m] (PerArea)
  double E = 0.0;          // Ē_c [Pa] (Modulus): k̄n = Ē_c / (R1 + R2)
  double kappa = 2.0;      // k̄n / k̄s (Modulus)
  double sigma_c = 0.0;    // tensile strength σ̄c [Pa]
  double tau_c = 0.0;      // shear strength τ̄c [Pa]
  double lambda = 1.0;     // radius multiplier λ̄
  // Viscous dashpot on the relative velocity of the bonded balls (normal and shear), as for
  // contacts: Absolute c [Ns/m] or CriticalRatio c = 2 β sqrt(m* k̄ Ā). Not part of the stress
  // checked for breakage (it is not stored in the bond).
  DampingMode damping = DampingMode::None;
  double cn = 0.0, cs = 0.0, beta_n = 0.0, beta_s = 0.0;
  // Installation: pairs whose gap d - R1 - R2 is below install_gap x min(R1, R2) get a bond.
  double install_gap = 0.01;

  double normal_stiffness(double r1, double r2) const;  // k̄n [Pa/m]
  double shear_stiffness(double r1, double r2) const;   // k̄s [Pa/m]
  // Throws std::invalid_argument "<where>.<field>: ..." for negative strengths, non-positive
  // stiffness or λ̄ etc.
  void validate(const std::string& where) const;
};

// Per-pair block layout (exposed for tests and diagnostics).
namespace bond_slot {
inline constexpr int kActive = 0;  // 1 while bonded, 0 otherwise   (even field)
inline constexpr int kFn = 1;      // F̄n, compression positive [N]  (even)
inline constexpr int kRadius = 2;  // R̄ fixed at installation [m]   (even)
inline constexpr int kEvenWidth = 3;
inline constexpr int kFs = 0;      // F̄s on b [N]                   (odd field, 3)
inline constexpr int kM = 3;       // bond moment on b [N m]        (odd, 3): twist ∥ n, bending ⊥ n
inline constexpr int kN = 6;       // contact normal of the last update (odd, 3)
inline constexpr int kOddWidth = 9;
}  // namespace bond_slot

struct BondLoads {
  double fn = 0.0;      // F̄n, compression positive
  Vec3 fs = Vec3::Zero(), twist = Vec3::Zero(), bending = Vec3::Zero();
  double radius = 0.0;
  double sigma_max = 0.0, tau_max = 0.0;  // peripheral stresses of the last update
};

class BondPart : public ContactPart {
 public:
  explicit BondPart(BondModel model);
  std::string name() const override { return "parallel_bond"; }
  void attach(System& system) override;
  double extra_stiffness(const System& system, std::size_t ball) const override;
  void add_forces(System& system, ForceSink& sink) override;

  const BondModel& model() const { return model_; }
  // Bonds every pair of the current list whose gap is below model().install_gap x min radius.
  // Call after System::prepare() (the list must exist). Returns the number of new bonds.
  std::size_t install(System& system);
  // Bonds the pair of slots (i, j) if it is in the pair list; returns false otherwise.
  bool install_pair(System& system, std::size_t i, std::size_t j);

  std::size_t installed() const { return installed_; }
  std::size_t broken() const { return broken_; }
  std::size_t active(const System& system) const;
  bool is_bonded(const System& system, std::size_t pair) const;
  BondLoads loads(const System& system, std::size_t pair) const;
  // Elastic energy stored in all intact bonds [J].
  double elastic_energy(const System& system) const;

 private:
  void refresh_list(const System& system);
  BondModel model_;
  int even_ = -1, odd_ = -1;
  std::vector<std::uint32_t> bonded_;  // pair indices with an intact bond (refreshed on rebuild)
  std::vector<std::vector<std::size_t>> broke_at_;  // per thread: positions in bonded_ broken this step
  std::int64_t list_rebuilds_ = -1;
  std::size_t list_size_ = 0;
  std::size_t installed_ = 0, broken_ = 0;
};

// Finds the BondPart of a System (nullptr if it has none).
BondPart* find_bond_part(System& system);
const BondPart* find_bond_part(const System& system);

}  // namespace tilth::solver
