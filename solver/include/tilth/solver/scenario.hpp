#pragma once
// Scenario files (JSON): balls, walls, contact law and a list of stages, validated strictly
// (unknown fields, wrong types, non-positive radius/density/stiffness, a time step above the stable
// limit: errors naming the file and the field). Schema: docs/solver.md, "Scenario files".
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/solver/effect_parts.hpp"
#include "tilth/solver/insertion.hpp"
#include "tilth/solver/system.hpp"

namespace tilth::solver {

struct WallSpec {
  Wall wall;
  std::string stage;  // empty: present from the start; else added when this stage begins
};

struct StageSpec {
  std::string name;
  std::int64_t steps = 0;
  double local_damping = 0.0;
  std::map<std::string, Vec3> wall_velocity;  // set at the stage start
  std::string record_wall;                    // wall whose force is recorded
  double mean_window_m = 0.0;  // mean force over the last this much travel of record_wall (0: whole stage)
  std::int64_t sample_every = 100;
};

struct Scenario {
  std::string source;  // file name (for messages)
  std::string name;
  std::uint64_t seed = 1;
  SystemOptions options;
  ContactModel contact;
  std::vector<WallSpec> walls;
  std::vector<InsertionRegion> inserts;
  std::vector<StageSpec> stages;
  std::int64_t vtk_every = 0;
  // Effect parts that act in a generic scenario ("effects", kind "generic": the ball–ball parts;
  // a generic scenario has no loading speed, bonds or tool). `porosity` is the specimen's, for
  // parts that need it (a capillary bridge's volume follows the pore water).
  EffectBlocks effects;
  double porosity = 0.4;
};

// Throws std::invalid_argument "<source>: <field>: <problem>".
Scenario parse_scenario(const nlohmann::json& j, const std::string& source);
// Reads a file; malformed JSON or a missing file is reported with the file name.
nlohmann::json read_json_file(const std::string& path);
Scenario load_scenario(const std::string& path);

struct StageResult {
  std::string name;
  std::int64_t steps = 0;
  double wall_s = 0.0;
  double particle_steps_per_second = 0.0;
  std::string record_wall;
  Vec3 mean_force = Vec3::Zero();   // over the window
  double window_travel_m = 0.0;     // travel covered by the window
  std::vector<double> t, travel, fx, fy, fz;  // samples
  PhaseTimes phases;          // time per phase of the step within this stage
  std::int64_t rebuilds = 0;  // neighbour-list rebuilds within this stage
  std::size_t pairs = 0, touching = 0;  // at the end of the stage
};

struct ScenarioResult {
  std::string name;
  std::size_t balls = 0;
  double dt = 0.0;
  int threads = 1;
  std::uint64_t seed = 0;
  std::vector<StageResult> stages;
  nlohmann::json to_json(bool with_series) const;
};

struct RunSettings {
  std::string out_dir;           // empty: write nothing
  std::int64_t vtk_every = -1;   // -1: as in the scenario; 0: none
  int threads = 0;               // 0: as in the scenario
  bool quiet = true;
  std::string checkpoint_path;   // non-empty: write an HDF5 checkpoint after the last stage
};

// Builds the System (insertion, walls) of a scenario before any stage runs.
System build_system(const Scenario& sc, int threads_override = 0);
ScenarioResult run_scenario(const Scenario& sc, const RunSettings& settings);

}  // namespace tilth::solver
