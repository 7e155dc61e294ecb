#pragma once
// HDF5 checkpoint of the full state of a System: balls, pair list and contact history (incl. parts'
// extra fields), ball–wall contacts and their history, walls (geometry, material, pose, velocity),
// contact law, options, time, step counter and neighbour-list references. Restoring and running
// on gives bit-identical results to never having stopped (same thread count).
#include <string>

#include "tilth/solver/system.hpp"

namespace tilth::solver {
// Throws std::runtime_error naming the file on any HDF5 failure.
void save_checkpoint(const System& s, const std::string& path);
// Replaces the state of `s` (parts must already be added: their per-pair fields are checked
// against the file). Missing, truncated or foreign files: std::runtime_error naming the file.
void load_checkpoint(System& s, const std::string& path);
}  // namespace tilth::solver
