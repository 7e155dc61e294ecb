#pragma once
// Legacy-VTK snapshots that ParaView opens: balls as points (radius, velocity, force, spin, id;
// use the Glyph filter with "radius" as scale) and walls as polygon surfaces.
#include <string>

#include "tilth/solver/system.hpp"

namespace tilth::solver {
void write_vtk_balls(const System& s, const std::string& path);
// Planes are drawn as squares of side `plane_size` centred at the balls' centroid projection.
void write_vtk_walls(const System& s, const std::string& path, double plane_size = 0.0);
}  // namespace tilth::solver
