// The rehearsal battery of the diagnosis through designs on the chaotic stand-in (the analytic draft
// with its effects' surrogates, each run one draw 4% around it that reports no error, like a
// reduced soil-bin cut on one specimen). A benchmark, never tuned to: every case's strength,
// speeds, depths and data seed are drawn afresh from SEED, and the user's three steps are run
//     fit (emulator path) → diagnose (through designs) → --add best (refit each, keep the best)
// and scored against what was planted, with the totals against the holds of issue 28.
//
//   build/tests/bench_designs_battery [SEED] [CASE...]     # SEED default: the clock (printed)
//
// Cases: every registered effect planted strong and weak (near what 36 data points at 2% resolve),
// held_cohesion (a cause outside the registry: the soil's cohesion off the value the job holds,
// with its plausible range stated), null_1..null_4.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/diagnosis/add_effect.hpp"
#include "tilth/calibration/diagnosis/diagnosis.hpp"
#include "tilth/calibration/effects/analytic_surrogate.hpp"
#include "tilth/calibration/executors.hpp"
#include "tilth/calibration/fit/fit.hpp"
#include "tilth/calibration/fit/job.hpp"

using namespace tilth::calibration;
namespace fs = std::filesystem;

namespace {

constexpr double kScatter = 0.04, kNoise = 0.02;

SimulationResult chaotic_draft(const SimulationRequest& r, int threads) {
  SimulationRequest q = r;
  q.simulator = "analytic.draft_effects";
  SimulationResult res = simulator("analytic.draft_effects")(q, threads);
  std::seed_seq seq{static_cast<std::uint64_t>(std::hash<std::string>{}(r.to_json().dump())), r.seed};
  std::mt19937_64 rng(seq);
  std::normal_distribution<double> N(0.0, 1.0);
  for (auto& [name, o] : res.observables) o.value *= 1.0 + kScatter * N(rng);
  return res;
}

const std::map<std::string, double> kSoil = {{"phi_deg", 32.0},     {"delta_deg", 20.0},   {"cohesion_Pa", 3000.0},
                                             {"adhesion_Pa", 400.0}, {"gamma_kg_m3", 1700.0}, {"surcharge_Pa", 0.0}};

// A number in [lo, hi) from SEED and a tag, so a case's draw does not depend on which others run.
double uniform(std::uint64_t seed, const std::string& tag, double lo, double hi) {
  std::seed_seq seq{seed, static_cast<std::uint64_t>(std::hash<std::string>{}(tag))};
  std::mt19937_64 rng(seq);
  return lo + (hi - lo) * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
}

struct Case {
  std::string name, effect;                 // effect: what --add best should keep ("none": a null)
  std::map<std::string, double> planted;    // beyond the soil
  std::vector<double> speeds, depths;
  std::uint64_t data_seed = 0;
};

Case draw_case(std::uint64_t seed, const std::string& name) {
  Case c;
  c.name = name;
  auto u = [&](const std::string& what, double lo, double hi) { return uniform(seed, name + ":" + what, lo, hi); };
  const bool strong = name.size() > 7 && name.substr(name.size() - 7) == "_strong";
  const std::string base = name.substr(0, name.rfind('_'));
  if (base == "damping_line") {
    c.planted = strong ? std::map<std::string, double>{{"damping_c0", u("c0", 25, 60)}, {"damping_c1", u("c1", -10, -4)}}
                       : std::map<std::string, double>{{"damping_c0", u("c0", 8, 14)}, {"damping_c1", u("c1", -2.5, -1)}};
  } else if (base == "rolling_resistance") {
    c.planted = {{"rolling_mu_r", strong ? u("mu", 0.15, 0.3) : u("mu", 0.04, 0.07)}};
  } else if (base == "capillary") {
    c.planted = {{"capillary_water", strong ? u("w", 0.1, 0.2) : u("w", 0.03, 0.05)}};
  } else if (base == "tool_friction") {
    c.planted = {{"tool_mu_ratio", strong ? u("ratio", 1.3, 1.6) : u("ratio", 1.1, 1.18)}};
  } else if (name == "held_cohesion") {
    c.planted = {{"cohesion_Pa", kSoil.at("cohesion_Pa") * u("factor", 1.2, 1.4)}};
  }
  c.effect = name.rfind("null", 0) == 0 ? "none" : name == "held_cohesion" ? "held:cohesion_Pa" : base;
  for (int k = 0; k < 6; ++k) c.speeds.push_back(std::round(100 * u("v" + std::to_string(k), 0.8 + 0.55 * k, 1.35 + 0.55 * k)) / 100);
  for (int k = 0; k < 3; ++k) c.depths.push_back(std::round(1000 * u("d" + std::to_string(k), 0.1 + 0.1 * k, 0.18 + 0.1 * k)) / 1000);
  c.data_seed = static_cast<std::uint64_t>(u("seed", 1e5, 9e5));
  return c;
}

std::string write_case(const Case& c, const fs::path& dir) {
  fs::create_directories(dir);
  auto truth = kSoil;
  for (const auto& [k, v] : c.planted) truth[k] = v;
  std::mt19937_64 rng(c.data_seed);
  std::normal_distribution<double> N(0.0, 1.0);
  nlohmann::json points = nlohmann::json::array();
  for (double d : c.depths)
    for (double v : c.speeds) {
      SimulationRequest r;
      r.simulator = "analytic.draft_effects";
      r.scenario = {{"speed_m_s", v}, {"depth_m", d}, {"tool_width_m", 0.228}, {"rake_deg", 25.0}};
      r.parameters = truth;
      const auto res = simulator("analytic.draft_effects")(r, 1);
      for (const char* obs : {"draft_N", "vertical_N"}) {
        const double f = res.observables.at(obs).value, sigma = kNoise * std::fabs(f);
        points.push_back({{"observable", obs}, {"value", f + sigma * N(rng)}, {"sigma", sigma},
                          {"covariates", {{"speed_m_s", v}, {"depth_m", d}}}});
      }
    }
  nlohmann::json data = {{"kind", "soil_bin"},
                         {"name", "bin"},
                         {"provenance",
                          {{"type", "synthetic"},
                           {"source", "drawn by tests/bench/designs_battery, never a measurement"},
                           {"command", "build/tests/bench_designs_battery SEED"},
                           {"parameters", truth},
                           {"seed", c.data_seed},
                           {"noise", kNoise}}},
                         {"units", {{"draft_N", "N"}, {"vertical_N", "N"}, {"speed_m_s", "m/s"}, {"depth_m", "m"}}},
                         {"scenario", {{"tool_width_m", 0.228}, {"rake_deg", 25.0}}},
                         {"points", points}};
  std::ofstream(dir / "bin.json") << data.dump(2);
  nlohmann::json params = nlohmann::json::object();
  for (const auto& [name, value] : kSoil) params[name] = value;
  params["gamma_kg_m3"] = nlohmann::json::parse(R"({"bounds": [1000, 2500], "start": 2040})");
  params["cohesion_Pa"] = {{"value", kSoil.at("cohesion_Pa")}, {"fixed", true}, {"bounds", {1000.0, 8000.0}}};
  nlohmann::json job = {{"name", c.name},
                        {"simulator", "bench.chaotic_draft"},
                        {"datasets", {"bin.json"}},
                        {"parameters", params},
                        {"optimiser", {{"method", "emulator"}}},
                        {"seed", 7}};
  std::ofstream(dir / "job.json") << job.dump(2);
  return (dir / "job.json").string();
}

struct Score {
  std::string kept = "none";
  bool significant = false, worse = false, inside = true;
  double rms_before = 0, rms_after = 0, drop_ratio = 0, wall_s = 0;
};

Score run_case(const Case& c, const fs::path& dir, Executor& exec) {
  const auto t0 = std::chrono::steady_clock::now();
  Score s;
  const Job job = load_job(write_case(c, dir));
  const FitResult fit = run_fit(job, exec);
  const Diagnosis d = diagnose(job, fit, exec);
  std::ofstream(dir / "diagnosis.md") << diagnosis_markdown(d);
  s.rms_before = std::sqrt(d.rss / std::max(1, d.n_rows));
  s.significant = !d.refit_to_settle.empty();
  if (s.significant) {
    std::vector<AddEffectResult> results;
    for (const auto& e : d.refit_to_settle) results.push_back(add_effect(job, fit, e, exec));
    const AddedComparison cmp = compare_added_effects(results);
    const AddEffectResult& best = results[cmp.order.front()];
    std::ofstream(dir / "before_after.md") << before_after_markdown(best) << "\n" << cmp.markdown;
    s.kept = best.effect;
    s.worse = best.refit_worse_than_baseline();
    s.rms_after = best.after.rms;
    s.drop_ratio = best.drop_ratio;
    for (const auto& p : best.effect_parameters) {
      const auto it = c.planted.find(p.name);
      if (it != c.planted.end()) s.inside = s.inside && p.interval_lo <= it->second && it->second <= p.interval_hi;
    }
  }
  s.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint64_t seed = argc > 1 ? std::stoull(argv[1]) : static_cast<std::uint64_t>(std::time(nullptr));
  std::vector<std::string> names;
  for (int k = 2; k < argc; ++k) names.push_back(argv[k]);
  if (names.empty())
    names = {"damping_line_strong", "damping_line_weak",  "rolling_resistance_strong", "rolling_resistance_weak",
             "capillary_strong",    "capillary_weak",     "tool_friction_strong",      "tool_friction_weak",
             "held_cohesion",       "null_1",             "null_2",                    "null_3",
             "null_4"};
  register_builtin_simulators();
  register_effect_simulators();
  register_simulator("bench.chaotic_draft", chaotic_draft);
  ExecutorOptions eo;
  eo.threads = 2;
  eo.quiet = true;
  auto exec = make_executor(eo);
  const fs::path out = fs::path("out") / fmt::format("designs_battery_{}", seed);
  std::cout << fmt::format("designs battery, SEED {} (cases in {})\n", seed, out.string());
  std::cout << fmt::format("{:<26} {:<20} {:<20} {:>7} {:>7} {:>7} {:>7} {:>6} {:>6}\n", "case", "planted", "kept", "RMS0",
                           "RMS1", "drop/p", "inside", "worse", "wall");
  int planted = 0, kept = 0, inside = 0, nulls = 0, null_flags = 0, refits = 0, worse = 0, within2 = 0, rms_ok = 0;
  for (const auto& name : names) {
    const Case c = draw_case(seed, name);
    Score s;
    try {
      s = run_case(c, out / name, *exec);
    } catch (const std::exception& e) {
      std::cout << name << ": failed: " << e.what() << "\n";
      continue;
    }
    std::cout << fmt::format("{:<26} {:<20} {:<20} {:>7.3g} {:>7.3g} {:>7.3g} {:>7} {:>6} {:>5.0f}s\n", name, c.effect,
                             s.kept, s.rms_before, s.rms_after, s.drop_ratio, s.significant ? (s.inside ? "yes" : "no") : "-",
                             s.worse ? "yes" : "no", s.wall_s)
              << std::flush;
    if (c.effect == "none") {
      ++nulls;
      null_flags += s.significant;
      continue;
    }
    ++planted;
    kept += s.kept == c.effect;
    inside += s.kept == c.effect && s.inside;
    if (s.significant) {
      ++refits;
      worse += s.worse;
      within2 += s.drop_ratio >= 0.5 && s.drop_ratio <= 2.0;
      rms_ok += s.rms_after <= 1.5;
    }
  }
  std::cout << fmt::format(
      "\nplanted kept by --add best {}/{} (hold >= 90%); planted values inside {}/{} (>= 90%); refits worse than "
      "baseline {}/{} (none); RMS after <= 1.5 {}/{}; drop within x2 of predicted {}/{} (>= 80%); nulls flagging "
      "something {}/{} (<= 5%)\n",
      kept, planted, inside, planted, worse, refits, rms_ok, refits, within2, refits, null_flags, nulls);
  return 0;
}
