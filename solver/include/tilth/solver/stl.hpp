#pragma once
// STL reader (ASCII and binary) and ASCII writer. Errors name the file and what was wrong.
#include <string>

#include "tilth/solver/wall.hpp"

namespace tilth::solver {
// Reads and welds an STL file (units as in the file); throws std::runtime_error on failure.
TriangleMesh load_stl(const std::string& path);
void save_stl_ascii(const TriangleMesh& mesh, const std::string& path, const std::string& solid_name = "tilth");
}  // namespace tilth::solver
