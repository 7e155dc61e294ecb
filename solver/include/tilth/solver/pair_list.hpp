#pragma once
// Ball–ball candidate pairs (the Verlet list) with their contact history in flat arrays.
//
// Pair p joins slots a[p] and b[p] (pairs of one owner a are consecutive). The base contact law keeps the shear spring force `fs` (force on
// b, in N), the last normal force `fn` and `flags`. Extension parts (bonds, capillary bridges...)
// register extra per-pair doubles with add_field(); they live in `extra` (stride extra_stride()) and
// are carried across rebuilds and re-sorts like `fs`, keyed by the pair of ball ids. A field marked
// `odd` changes sign when the pair's orientation (which ball is a) flips, e.g. a force on b.
#include <cstdint>
#include <string>
#include <vector>

#include "tilth/solver/types.hpp"

namespace tilth::solver {

namespace pair_flag {
inline constexpr std::uint8_t kTouching = 1;    // overlapping at the last evaluation (fs is live)
inline constexpr std::uint8_t kPersistent = 2;  // kept across rebuilds even beyond the list range
inline constexpr std::uint8_t kSliding = 4;     // |fs| reached mu fn at the last evaluation
inline constexpr std::uint8_t kPartState = 8;   // a part holds state in `extra` (carry it over)
}  // namespace pair_flag

struct PairField {
  std::string name;
  int offset = 0;
  int width = 0;
  bool odd = false;  // sign flips when a and b swap
};

// Scratch of the ball–ball force kernel (pair_forces.cpp): one touching pair of a thread's chunk,
// with the number of its owner group in the chunk and its squared centre distance.
struct TouchingPair {
  std::uint32_t p, run;
  double d2;
};

struct PairList {
  std::vector<std::uint32_t> a, b;  // slots; pairs grouped by a
  std::vector<Vec3> fs;             // shear spring force on b [N]
  std::vector<double> fn;           // normal force on b along n (last evaluation) [N]
  std::vector<std::uint8_t> flags;
  std::vector<double> extra;        // extra_stride() doubles per pair
  // Per-ball adjacency (CSR): pairs touching slot i are adj_pair[adj_start[i] .. adj_start[i+1]).
  std::vector<std::uint32_t> adj_start, adj_pair;

  std::size_t size() const { return a.size(); }
  // Registers `width` doubles of per-pair state; returns the offset within a pair's block.
  // Re-registering the same name returns the existing offset.
  int add_field(const std::string& name, int width, bool odd);
  const PairField* field(const std::string& name) const;
  int extra_stride() const { return stride_; }
  const std::vector<PairField>& fields() const { return fields_; }
  double* extra_of(std::size_t p) { return extra.data() + p * static_cast<std::size_t>(stride_); }
  const double* extra_of(std::size_t p) const { return extra.data() + p * static_cast<std::size_t>(stride_); }
  void resize(std::size_t n);
  void clear() { resize(0); }

 private:
  std::vector<PairField> fields_;
  int stride_ = 0;
};

}  // namespace tilth::solver
