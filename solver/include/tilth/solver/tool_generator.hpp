#pragma once
// Parametric tools emitted as triangle meshes (body frame: tool tip at the origin, moving in +x).
#include "tilth/solver/wall.hpp"

namespace tilth::solver {

// The blade of tests/bench/liggghts/make_tool_stl.py: a flat blade `width` wide, rising
// backwards (-x) at `rake_deg` for `length` along its slope, and a vertical shank `shank_width`
// wide from the blade's back up to z = shank_top. Same four triangles, same vertex order.
struct BladeTool {
  double width = 0.228, length = 0.12, rake_deg = 25.0, shank_width = 0.03, shank_top = 0.4;
};
TriangleMesh make_blade_tool(const BladeTool& p);

}  // namespace tilth::solver
