#pragma once
// A small soil-bin scenario (JSON) for determinism, checkpoint and input tests: 1000 balls poured
// into a 0.3 x 0.15 x 0.3 m box with a moving blade (header only).
#include <nlohmann/json.hpp>

inline nlohmann::json small_soilbin_json(int threads) {
  nlohmann::json j = nlohmann::json::parse(R"({
    "name": "small",
    "seed": 3,
    "dt": 4e-5,
    "skin": 0.003,
    "resort_every": 3,
    "contact": {"kn": 1.73e4, "ks": 8.64e3, "mu": 0.6, "cn": 2.0, "cs": 2.0, "tension_cutoff": true},
    "walls": [
      {"type": "box", "name": "bin", "lo": [0, 0, 0], "hi": [0.3, 0.15, 0.3]},
      {"type": "mesh", "name": "tool", "position": [0.02, 0.075, 0.04], "velocity": [1.0, 0, 0],
       "generator": {"kind": "blade", "width": 0.08, "length": 0.05, "rake_deg": 25, "shank_width": 0.02, "shank_top": 0.3}}
    ],
    "insert": [{"lo": [0.005, 0.005, 0.005], "hi": [0.295, 0.145, 0.15], "count": 1000, "density": 2950,
                "sizes": {"kind": "uniform", "r_min": 0.006, "r_max": 0.008}, "velocity": [0, 0, -0.5]}],
    "stages": [{"name": "all", "steps": 100}]
  })");
  j["threads"] = threads;
  return j;
}
