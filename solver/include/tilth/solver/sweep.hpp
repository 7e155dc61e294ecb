#pragma once
// Parametric cultivator sweep (the paper's tool, section 2.4 and Fig. 3: 228 mm wide, cutting angle
// 2γ = 70°, rake angle β = 25°), emitted as a closed triangle mesh.
//
// Body frame: travel along +x, y across, z up; the tip of the leading edge at the origin, which is
// also the lowest point of the tool (the working depth is measured to it).
//  - Wings: the two leading edges run back from the tip at ±γ to x, reaching y = ±width/2, i.e. over
//    a length width/(2 tan γ) in x. Each wing is a plate whose lower surface is swept from its
//    leading edge backwards and upwards along (−cos β, 0, sin β) over `wing_chord`; its upper
//    surface lies `wing_thickness` above, along the plate normal. Edges are closed by side faces.
//  - Shank: a vertical bar of `shank_width` (y) × `shank_thickness` (x), from the wings' rear centre
//    up to z = shank_top.
// The mesh is closed and consistently oriented (outward normals), validated by validate_tool_mesh.
#include "tilth/solver/wall.hpp"

namespace tilth::solver {

struct SweepParams {
  double width = 0.228;          // total width across the wing tips [m]
  double cutting_angle_deg = 70;  // 2γ, included angle of the leading edges in plan view
  double rake_deg = 25;           // β, rise of the wing surface backwards
  double wing_chord = 0.07;       // extent of the wing surface along its slope [m]
  double wing_thickness = 0.008;  // plate thickness [m]
  double shank_width = 0.03;      // [m] across (y)
  double shank_thickness = 0.02;  // [m] along travel (x)
  double shank_top = 0.55;        // z of the shank's top in the body frame [m]
};

// Throws std::invalid_argument "tool.generator.<field>: ..." for out-of-range parameters.
TriangleMesh make_sweep(const SweepParams& p);
// Length of the tool in x (tip to the rear of the shank) and the height of the wings' rear edge.
double sweep_length_x(const SweepParams& p);

}  // namespace tilth::solver
