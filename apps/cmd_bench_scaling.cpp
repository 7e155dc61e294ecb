// tilth bench scaling: the cohesionless bin of the LIGGGHTS comparison
// (solver/scenarios/soilbin_liggghts.json) at several ball counts, its box widened in x and y by
// the same factor so the balls per floor area, the fill depth and the size distribution stay the
// same; a fixed number of settle and cut steps per size, and the cost per particle-step of each
// against the smallest. With --threads-compare one size also runs at 1 thread, for the speed-up.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>

#include "bench_scaling.hpp"
#include "tilth/solver/scenario.hpp"

namespace tilth::app {

namespace {

using nlohmann::json;

json& named(json& arr, const std::string& name, const std::string& what) {
  for (auto& e : arr)
    if (e.value("name", "") == name) return e;
  throw std::invalid_argument("bench scaling: the scenario has no " + what + " named \"" + name + "\"");
}

// The scenario at `balls` balls: the insertion region widened by s = sqrt(balls / count) in x and
// y, so the balls per volume it is filled at stay the same at every size, and the box with it (its
// margins to the region kept); the tool kept at the same relative place across the bin.
json scaled(json j, long long balls, const std::string& file) {
  if (j.at("insert").size() != 1) throw std::invalid_argument(file + ": bench scaling needs exactly one insert region");
  json& ins = j["insert"][0];
  json& box = named(j["walls"], "bin", "box wall");
  if (ins.at("count").get<long long>() == balls) return j;  // the shipped work as it is
  const double s = std::sqrt(static_cast<double>(balls) / ins.at("count").get<double>());
  for (int a = 0; a < 2; ++a) {
    const double lo = box["lo"][a].get<double>(), hi = box["hi"][a].get<double>();
    const double ins_lo = ins["lo"][a].get<double>(), ins_hi = ins["hi"][a].get<double>();
    const double new_ins_hi = ins_lo + (ins_hi - ins_lo) * s, new_hi = new_ins_hi + (hi - ins_hi);
    ins["hi"][a] = new_ins_hi;
    box["hi"][a] = new_hi;
    if (a == 1) {
      json& tool = named(j["walls"], "tool", "wall");
      tool["position"][1] = lo + (tool["position"][1].get<double>() - lo) * (new_hi - lo) / (hi - lo);
    }
  }
  ins["count"] = balls;
  return j;
}

struct Timing {
  double wall_s = 0.0;
  long long particle_steps = 0;
  double ns() const { return particle_steps > 0 ? 1e9 * wall_s / static_cast<double>(particle_steps) : 0.0; }
  json to_json() const {
    return {{"wall_s", wall_s}, {"ns_per_particle_step", ns()},
            {"particle_steps_per_second", wall_s > 0 ? static_cast<double>(particle_steps) / wall_s : 0.0}};
  }
};

// One run of the scaled scenario; `total` is settle + cut (insertion is not timed).
json run_size(const json& base, const std::string& file, long long balls, int threads, Timing& total) {
  using namespace tilth::solver;
  json j = scaled(base, balls, file);
  j["threads"] = threads;
  const Scenario sc = parse_scenario(j, file);
  RunSettings rs;
  rs.vtk_every = 0;
  const ScenarioResult r = run_scenario(sc, rs);
  const json& hi = named(j["walls"], "bin", "box wall")["hi"];
  const json& ins = j["insert"][0];
  json out = {{"balls", r.balls}, {"threads", r.threads}, {"box_hi_m", hi}, {"insert_lo_m", ins["lo"]}, {"insert_hi_m", ins["hi"]}};
  total = {};
  for (const auto& st : r.stages) {
    Timing t{st.wall_s, static_cast<long long>(r.balls) * st.steps};
    json o = t.to_json();
    o["steps"] = st.steps;
    o["pairs"] = st.pairs;
    o["touching_pairs"] = st.touching;
    o["rebuilds"] = st.rebuilds;
    // Where a size's extra cost goes (a cache-bound phase grows with the ball count first).
    const auto& ph = st.phases;
    o["phase_s"] = {{"kick_drift", ph.kick_drift}, {"walls_move", ph.walls_move}, {"rebuild", ph.rebuild},
                    {"pair_forces", ph.pair_forces}, {"parts", ph.parts}, {"wall_forces", ph.wall_forces},
                    {"kick", ph.kick}};
    out[st.name] = o;
    total.wall_s += t.wall_s;
    total.particle_steps += t.particle_steps;
  }
  out["total"] = total.to_json();
  std::fprintf(stderr, "bench scaling: %zu balls, %d thread%s: %.2f s, %.1f ns per particle-step\n", r.balls,
               r.threads, r.threads == 1 ? "" : "s", total.wall_s, total.ns());
  return out;
}

}  // namespace

void add_scaling_options(CLI::App& sub, ScalingOpts& o) {
  const std::string only = " (scaling only)";
  sub.add_option("--sizes", o.sizes, "Run the bin at these ball counts, the box widened to keep density and depth" + only)
      ->check(CLI::PositiveNumber)->capture_default_str();
  sub.add_flag("--threads-compare", o.threads_compare, "Also run one size at 1 thread and at --threads, for the speed-up" + only);
  sub.add_option("--compare-size", o.compare_size, "Ball count of the thread comparison" + only)
      ->check(CLI::PositiveNumber)->capture_default_str();
}

int run_bench_scaling(const ScalingOpts& o, const std::string& scenario, int threads, long long seed, double v,
                      double c) {
  if (o.threads_compare && threads < 2)
    throw std::invalid_argument("bench scaling: --threads-compare compares 1 thread with --threads, which must be > 1");
  json base = tilth::solver::read_json_file(scenario);
  base["seed"] = seed;
  base["contact"]["cn"] = c;
  base["contact"]["cs"] = c;
  named(base["stages"], "settle", "stage")["steps"] = o.settle;
  json& cut = named(base["stages"], "cut", "stage");
  cut["steps"] = o.cut;
  cut["wall_velocity"]["tool"] = {v, 0.0, 0.0};
  // Each size's own series would only cost time; the timing is what is wanted.
  cut["sample_every"] = o.cut;

  json out = {{"scenario", scenario}, {"seed", seed}, {"threads", threads}, {"settle_steps", o.settle},
              {"cut_steps", o.cut}, {"sizes", json::array()}};
  double smallest = 0.0, worst = 1.0;
  json compare;
  // The thread comparison's two runs go back to back, so both see the same machine load; at a
  // size of the sweep its --threads run is the sweep's own.
  auto compare_with = [&](const json& many_row, const Timing& many) {
    Timing one;
    run_size(base, scenario, o.compare_size, 1, one);
    compare = {{"balls", many_row["balls"]}, {"threads", {1, threads}}, {"wall_s", {one.wall_s, many.wall_s}},
               {"ns_per_particle_step", {one.ns(), many.ns()}},
               {"speed_up", many.wall_s > 0 ? one.wall_s / many.wall_s : 0.0}};
  };
  for (long long n : o.sizes) {
    Timing t;
    json row = run_size(base, scenario, n, threads, t);
    if (out["sizes"].empty()) smallest = t.ns();
    const double ratio = smallest > 0 ? t.ns() / smallest : 0.0;
    row["cost_ratio_to_first"] = ratio;
    worst = std::max(worst, std::max(ratio, ratio > 0 ? 1.0 / ratio : 1.0));
    out["sizes"].push_back(row);
    if (o.threads_compare && n == o.compare_size && compare.is_null()) compare_with(row, t);
  }
  // The cost per particle-step of each size against the first; the aim is flat within 20 %.
  out["max_cost_ratio"] = worst;
  out["flat_within_20_percent"] = worst <= 1.2;
  if (o.threads_compare && compare.is_null()) {
    Timing many;
    const json row = run_size(base, scenario, o.compare_size, threads, many);
    compare_with(row, many);
  }
  if (o.threads_compare) out["threads_compare"] = compare;
  std::cout << out.dump(2) << std::endl;
  return 0;
}

}  // namespace tilth::app
