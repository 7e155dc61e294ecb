#!/usr/bin/env python3
"""Regenerates the example data sets of experiments_data/examples/ (synthetic, stated parameters,
seed and noise). An independent Python implementation of the analytic models of
calibration/include/tilth/calibration/models/analytic.hpp (PHYSICS.md section 6, Mohr-Coulomb), so
fitting these files with `tilth fit` also cross-checks the C++ model.

    python3 experiments_data/examples/make_examples.py
"""
import json, math, os, random

HERE = os.path.dirname(os.path.abspath(__file__))
G = 9.81


def draft(phi, delta, c, ca, gamma, q, d, v, w=0.228, rake=25.0):
    a, p, dl = map(math.radians, (rake, phi, delta))
    cot = lambda x: math.cos(x) / math.sin(x)

    def F(b):
        cbp = cot(b + p)
        D = math.cos(a + dl) + math.sin(a + dl) * cbp
        if D <= 0 or b + p >= math.pi:
            return math.inf
        Ng = (cot(a) + cot(b)) / (2 * D)
        Nc = (1 + cot(b) * cbp) / D
        Nca = (1 - cot(a) * cbp) / D
        Nq = (cot(a) + cot(b)) / D
        Na = (math.tan(b) + cbp) / ((1 + math.tan(b) * cot(a)) * D)
        f = (gamma * G * d * d * Ng + c * d * Nc + ca * d * Nca + q * d * Nq + gamma * v * v * d * Na) * w
        return f if f > 0 else math.inf

    lo, hi = math.radians(0.5), math.radians(89.5)
    grid = [lo + (hi - lo) * i / 2000 for i in range(2001)]
    k = min(range(len(grid)), key=lambda i: F(grid[i]))
    x0, x1 = grid[max(0, k - 1)], grid[min(2000, k + 1)]
    g = (math.sqrt(5) - 1) / 2
    for _ in range(200):
        m1, m2 = x1 - g * (x1 - x0), x0 + g * (x1 - x0)
        if F(m1) < F(m2):
            x1 = m2
        else:
            x0 = m1
    b = 0.5 * (x0 + x1)
    return F(b) * math.sin(a + dl) + ca * d * w * cot(a)


def write(name, doc):
    with open(os.path.join(HERE, name), "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")


COMMAND = "python3 experiments_data/examples/make_examples.py"


def soil_bin():
    truth = {"phi_deg": 28.0, "delta_deg": 20.0, "cohesion_Pa": 4000.0, "adhesion_Pa": 0.0, "gamma_kg_m3": 1700.0,
             "surcharge_Pa": 0.0}
    seed, noise = 20261213, 0.02
    rng = random.Random(seed)
    pts = []
    for d in (0.1, 0.2, 0.3):
        for v in (0.8, 1.5, 2.8, 4.1):
            f = draft(truth["phi_deg"], truth["delta_deg"], truth["cohesion_Pa"], truth["adhesion_Pa"],
                      truth["gamma_kg_m3"], truth["surcharge_Pa"], d, v)
            pts.append({"observable": "draft_N", "value": round(f * (1 + noise * rng.gauss(0, 1)), 3),
                        "sigma": round(noise * f, 3), "covariates": {"speed_m_s": v, "depth_m": d}})
    write("soil_bin_analytic.json", {
        "kind": "soil_bin", "name": "soil_bin_analytic",
        "description": "Draft of a 228 mm tine (rake 25 deg) from the universal earthmoving equation, 2% noise",
        "provenance": {"type": "synthetic", "source": "analytic model, PHYSICS.md section 6", "command": COMMAND,
                       "parameters": truth, "seed": seed, "noise": noise,
                       "note": "noise: relative Gaussian, sigma = 2% of the noiseless value"},
        "units": {"draft_N": "N", "speed_m_s": "m/s", "depth_m": "m"},
        "scenario": {"tool_width_m": 0.228, "rake_deg": 25.0},
        "points": pts})


def shear_box():
    truth = {"cohesion_Pa": 4000.0, "phi_deg": 28.0}  # the soil-bin example's soil
    seed, noise = 20261214, 0.02
    rng = random.Random(seed)
    pts = []
    for sn in (1e4, 2e4, 4e4, 6e4):
        peak = truth["cohesion_Pa"] + sn * math.tan(math.radians(truth["phi_deg"]))
        pts.append({"observable": "peak_shear_Pa", "value": round(peak * (1 + noise * rng.gauss(0, 1)), 2),
                    "sigma": round(noise * peak, 2), "covariates": {"normal_stress_Pa": sn}})
        xs = [0.001, 0.002, 0.004, 0.008]
        ys = [round(peak * math.tanh(x / 0.002) + noise * peak * rng.gauss(0, 1), 2) for x in xs]
        pts.append({"observable": "shear_stress_Pa", "covariates": {"normal_stress_Pa": sn},
                    "series": {"axis": "displacement_m", "x": xs, "values": ys, "sigma": round(noise * peak, 2)}})
    write("shear_box_analytic.json", {
        "kind": "shear_box", "name": "shear_box_analytic",
        "description": "Mohr-Coulomb peaks and tau = peak tanh(x / 2 mm) series per normal stress, 2% noise",
        "provenance": {"type": "synthetic", "source": "analytic Mohr-Coulomb shear box (analytic.shear)",
                       "command": COMMAND, "parameters": truth, "seed": seed, "noise": noise,
                       "note": "noise: Gaussian, sigma = 2% of the peak at that normal stress"},
        "units": {"peak_shear_Pa": "Pa", "shear_stress_Pa": "Pa", "normal_stress_Pa": "Pa", "displacement_m": "m"},
        "points": pts})


if __name__ == "__main__":
    soil_bin()
    shear_box()
