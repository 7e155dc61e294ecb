#pragma once
// The soil bin (issue 4): a sweep (or any tool mesh) drawn at a set depth and speed through a bin of
// settled soil; draft and vertical force over a detected steady state with batch-means errors,
// measurement spheres, surface profile. JSON schema and fidelity levels: docs/solver.md,
// "Soil bin".
//
// Fidelity (sizes, counts and durations only; the physics is the same):
//  - "paper": bin 1.0 x 1.0 x 0.45 m, 10,000 balls at 37.36 % porosity. The paper's "10,000 balls of
//    r 10-13 mm" cannot fill that bin (they fill ~0.1 m of it, PHYSICS §7); we keep the count, the bin
//    and the 10:13 radius ratio and scale the radii to fill it: r = 16.3-21.2 mm. Then
//    kn = pi R E_c/2 at E_c = 0.55 MPa is 1.41e4-1.83e4 N/m, bracketing the paper's Kn 1.73e4
//    (which is the value for R = 20 mm), whereas 10-13 mm balls would give 0.86e4-1.12e4.
//  - "reduced": bin 1.0 x 0.4 x 0.35 m, radii x 1.5 of paper (24.5-31.8 mm), ~920 balls; a cut at
//    0.8 m/s takes ~4,000 steps (~1-3 s on one core); seed-to-seed draft sd at 0.25 m depth 3-10 %
//    (up to ~10 % at 0.8 m/s, docs/measurements.md, "Chaos and scatter").
// Every field of a fidelity's defaults can be overridden in the scenario.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/solver/effect_parts.hpp"
#include "tilth/solver/bond.hpp"
#include "tilth/solver/insertion.hpp"
#include "tilth/solver/measure.hpp"
#include "tilth/solver/sweep.hpp"
#include "tilth/solver/system.hpp"

namespace tilth::solver {

// The paper's final bond values (section 3.9): k̄n 5e6, k̄s 2.5e6 Pa/m, σ̄ 2e4, τ̄ 1e4 Pa, λ̄ 1.
BondModel paper_soil_bin_bonds();

struct SoilBinSpec {
  std::string source = "soil_bin";  // for messages (file name)
  std::string fidelity = "reduced";
  // Bin: x along travel [0, length], y across [0, width], soil filled to `height` before settling.
  double length = 1.0, width = 0.4, height = 0.35;
  // Soil.
  SizeDistribution sizes = SizeDistribution::uniform(0.02448, 0.03183);
  double density = 2950.0;   // ball density [kg/m3] (the paper's 1850 kg/m3 bulk at ~37 % porosity)
  double porosity = 0.3736;  // target initial porosity (radius growth in the closed bin)
  // Packing: Grow (balls inserted small and grown to `porosity` in the closed bin, then settled) or
  // Pour (pour_count balls at their final radii placed at random in the bin box, then settled under
  // gravity: the LIGGGHTS way; the porosity is what the pour gives). pour_count 0: the count that
  // fills the box at `porosity`.
  enum class Packing { Grow, Pour } packing = Packing::Grow;
  std::size_t pour_count = 0;
  // Ball–ball law: deformability (E_c, kappa) unless kn > 0 (then fixed kn, ks).
  double E_c = 0.55e6, kappa = 2.0, mu = 0.6;
  double kn = 0.0, ks = 0.0;
  bool tension_cutoff = false;  // false: PFC's full dashpot
  // Tool.
  enum class ToolKind { Sweep, Mesh } tool_kind = ToolKind::Sweep;
  SweepParams sweep;
  std::string mesh_file;           // ToolKind::Mesh: STL or OBJ (body frame: travel +x, lowest point is the depth reference)
  double mesh_scale = 1.0;         // multiply file coordinates (e.g. 0.001 for mm)
  Vec3 tool_rotation_deg = Vec3::Zero();  // pose: Euler x, y, z [deg] applied to the body frame
  double tool_y = std::numeric_limits<double>::quiet_NaN();  // lateral position (NaN: bin centre)
  // Travel position of the tool's front at the start of the cut (the soil face is x = 0; NaN: half
  // a largest radius in front of it). A front past the face would start the tool inside the packing.
  double tool_x_start = std::numeric_limits<double>::quiet_NaN();
  double tool_kn = 1e9, tool_ks = 0.5e9;  // the paper's mesh stiffness (capped, docs/solver.md)
  double depth = 0.25;                    // depth_m below the settled surface
  double speed = 2.1;                     // speed_m_s
  // Parallel bonds (bonded's BondPart), installed on the settled specimen before the cut, so one
  // cached packing serves every bond parameter set. Bonds share the contacts' dashpot c(v).
  bool bonds = false;
  BondModel bond = paper_soil_bin_bonds();  // pb_kn, pb_ks (per area), pb_sigma, pb_tau, pb_lambda
  // Effect parts by name (effect_parts.hpp), read from "effects", starting from the parts' soil-bin
  // defaults (the paper's damping line; a file's "off" removes a part).
  EffectBlocks effects = default_effect_blocks("soil_bin");
  // Numerics and durations.
  std::uint64_t seed = 1;
  int threads = 1;
  double dt_safety = 0.5;
  double settle_time_s = 0.6;  // gravity settling (local damping 0.8) after radius growth
  double end_margin = 0.15;    // stop when the tool tip is this far from the rear wall [m]
  int samples = 400;           // force samples over the cut
  std::string cache_dir;       // settled specimens cached here (HDF5); empty: no cache
};

// Fidelity defaults, then every field present in `j` (unknown fields are errors naming the file).
SoilBinSpec soil_bin_spec_from_json(const nlohmann::json& j, const std::string& source);
// Checks the spec before anything runs; std::invalid_argument "<source>: <field>: <problem>".
void validate_soil_bin(const SoilBinSpec& s);
// Checks the tool's pose against the bin before anything runs (loads the mesh): a tool whose path
// misses the bin or crosses a side wall (tool.y), a front that starts inside the packing
// (tool.x_start), a depth below the tool's height or below the expected soil surface (depth_m).
// Same error form as validate_soil_bin. soil_bin_spec_from_json calls both.
void check_soil_bin_pose(const SoilBinSpec& s);
// The soil surface a tool's depth is checked against before a run [m]: a grown packing's fill
// height (bin.height; lifting the lid lets it swell by up to a ball diameter), or the highest a
// pour can settle to: its ball volume over the bin floor at 50 % porosity (looser than a pour
// settles) plus a largest ball diameter (the surface is a median column top), capped by
// bin.height. The settled surface of a run is checked again.
double expected_soil_surface(const SoilBinSpec& s);
// The tool's front x at the start of the cut before the run (tool_x_start, or half the largest
// radius of the size distribution in front of the face; a run uses the largest ball present).
double tool_front_start(const SoilBinSpec& s);
// The tool mesh of a spec (generator or file, scaled, validated) in its body frame.
TriangleMesh soil_bin_tool_mesh(const SoilBinSpec& s);

struct SoilBinResult {
  std::size_t balls = 0;
  double dt = 0.0, surface_z = 0.0, initial_porosity = 0.0, tool_kn_effective = 0.0, c_damping = 0.0;
  bool specimen_from_cache = false;
  double settle_wall_s = 0.0, cut_wall_s = 0.0;
  std::int64_t cut_steps = 0;
  // Steady state of the draft (MSER-5 truncation, 10 batch means).
  bool steady = false;
  std::string steady_note;
  double window_from_m = 0.0, window_to_m = 0.0;  // tool-tip x range of the window
  double draft_N = 0.0, draft_se = 0.0, vertical_N = 0.0, vertical_se = 0.0;
  // Series (every sample): time, tool-tip x, draft (−F_x on tool) and vertical (−F_z, downward +).
  std::vector<double> t, tip_x, draft, vertical;
  // Measurement spheres: initial state and when the tool tip passes each centre.
  std::vector<MeasureSphere> spheres;
  std::vector<MeasureResult> spheres_initial, spheres_passing;  // bonded's measure()
  double porosity = 0.0, porosity_se = 0.0, coordination = 0.0, coordination_se = 0.0, sliding = 0.0, sliding_se = 0.0;
  // Surface elevation across the bin behind the tool at the end (relative to surface_z).
  std::vector<double> profile_y, profile_dz;
  double profile_x = 0.0;
  double bonds_broken_fraction = std::numeric_limits<double>::quiet_NaN();  // NaN: no bonds
  // The same split by where the bond was at installation: inside the tool's path (the slab the tool
  // sweeps: its y extent, above its lowest point) or outside it; NaN when a region has no bonds.
  std::size_t bonds_in_path = 0, bonds_outside_path = 0;
  double bonds_broken_in_path = std::numeric_limits<double>::quiet_NaN();
  double bonds_broken_outside_path = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> bonds_broken;  // series: broken fraction at each sample (bonded runs)
  nlohmann::json to_json(bool with_series) const;
};

// Settles (or loads from the cache) and runs the cut. Throws std::invalid_argument for bad input.
SoilBinResult run_soil_bin(const SoilBinSpec& spec);

// Steady-state window of a series by MSER-5 (White 1997): batches of 5 samples, truncation d that
// minimises the standard error of the remaining mean, searched over the first half. Returns false
// (and `note`) if the best truncation lies beyond half of the series or fewer than 20 batches remain.
struct SteadyWindow {
  bool steady = false;
  std::size_t first = 0;  // first sample of the window
  double mean = 0.0, se = 0.0;  // batch-means mean and standard error (10 batches)
  std::string note;
};
SteadyWindow detect_steady_state(const std::vector<double>& y);
// Mean and standard error of y[first..] by `batches` batch means.
void batch_means(const std::vector<double>& y, std::size_t first, int batches, double& mean, double& se);

}  // namespace tilth::solver
