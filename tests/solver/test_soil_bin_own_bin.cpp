// The user's own soil bin: packing (grow or pour with a ball count), fixed springs, a constant
// damping, a tool mesh at a pose and depth; every bad pose named, with its field, before any run.
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tilth/solver/scenarios/soil_bin.hpp"

using namespace tilth::solver;

namespace {

// An ASCII STL of one vertical rectangle: x in [-0.05, 0], y in [y0, y1], z in [0, h] (body frame).
std::string plate_stl(const std::string& name, double y0, double y1, double h) {
  const std::string path = ::testing::TempDir() + "/" + name + ".stl";
  std::ofstream f(path);
  auto v = [&](double x, double y, double z) { f << "   vertex " << x << " " << y << " " << z << "\n"; };
  f << "solid plate\n";
  for (int t = 0; t < 2; ++t) {
    f << " facet normal 0 0 0\n  outer loop\n";
    if (t == 0) { v(0, y0, 0); v(0, y1, 0); v(-0.05, y1, h); }
    else { v(0, y0, 0); v(-0.05, y1, h); v(-0.05, y0, h); }
    f << "  endloop\n endfacet\n";
  }
  f << "endsolid plate\n";
  return path;
}

// A small poured bin (0.6 x 0.3 x 0.4 m, 20 and 26 mm balls) with a 0.2 m tall plate tool.
nlohmann::json poured_bin(const std::string& mesh) {
  return nlohmann::json::parse(R"({
    "bin": {"length": 0.6, "width": 0.3, "height": 0.4},
    "soil": {"density": 2950, "sizes": {"kind": "discrete", "radii": [0.020, 0.026], "mass_fractions": [0.5, 0.5]}},
    "packing": {"method": "pour", "count": 400},
    "contact": {"kn": 1.73e4, "ks": 8.64e3, "mu": 0.6, "tension_cutoff": true},
    "effects": {"damping_line": {"c0": 5.0, "c1": 0.0}},
    "depth_m": 0.08, "speed_m_s": 1.5,
    "tool": {"mesh_file": ")" + mesh + R"(", "x_start": -0.03, "y": 0.15, "kn": 1.73e4, "ks": 8.64e3}
  })");
}

std::string error_of(const nlohmann::json& j) {
  try {
    soil_bin_spec_from_json(j, "bin.json");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// Mean ball volume of the two sizes at half the mass each, from the number fractions m_k / r_k^3.
double mean_volume_20_26() {
  const double n20 = 0.5 / std::pow(0.020, 3), n26 = 0.5 / std::pow(0.026, 3);
  return 4.0 / 3.0 * kPi * (n20 * std::pow(0.020, 3) + n26 * std::pow(0.026, 3)) / (n20 + n26);
}

}  // namespace

TEST(SoilBinOwnBin, ReadsTheUsersBinToolAndPacking) {
  const std::string mesh = plate_stl("plate_ok", -0.05, 0.05, 0.2);
  const SoilBinSpec s = soil_bin_spec_from_json(poured_bin(mesh), "bin.json");
  EXPECT_EQ(s.packing, SoilBinSpec::Packing::Pour);
  EXPECT_EQ(s.pour_count, 400u);
  EXPECT_DOUBLE_EQ(s.length, 0.6);
  EXPECT_DOUBLE_EQ(s.kn, 1.73e4);
  EXPECT_DOUBLE_EQ(s.ks, 8.64e3);
  EXPECT_TRUE(s.tension_cutoff);
  EXPECT_EQ(s.tool_kind, SoilBinSpec::ToolKind::Mesh);
  EXPECT_DOUBLE_EQ(s.tool_x_start, -0.03);
  EXPECT_DOUBLE_EQ(tool_front_start(s), -0.03);
  // A constant damping: the damping line's block with c1 = 0, the same c at every speed.
  ASSERT_TRUE(s.effects.count("damping_line"));
  EXPECT_DOUBLE_EQ(s.effects.at("damping_line").at("c0"), 5.0);
  EXPECT_DOUBLE_EQ(s.effects.at("damping_line").at("c1"), 0.0);
  // The highest surface a pour can settle to: its solid volume at 50 % porosity over the floor,
  // plus a largest diameter.
  EXPECT_NEAR(expected_soil_surface(s), 400.0 * mean_volume_20_26() / (0.5 * 0.6 * 0.3) + 0.052, 1e-12);
  // Grown packings keep their fill height, and the default start clears the face by r_max / 2.
  const SoilBinSpec g = soil_bin_spec_from_json(nlohmann::json::object(), "bin.json");
  EXPECT_EQ(g.packing, SoilBinSpec::Packing::Grow);
  EXPECT_DOUBLE_EQ(expected_soil_surface(g), g.height);
  EXPECT_DOUBLE_EQ(tool_front_start(g), -0.5 * g.sizes.largest());
}

TEST(SoilBinOwnBin, BadPosesAreNamedBeforeAnyRun) {
  const std::string mesh = plate_stl("plate", -0.05, 0.05, 0.2);
  auto with = [&](const std::string& path, const nlohmann::json& v, const std::string& m = "") {
    nlohmann::json j = poured_bin(m.empty() ? mesh : m);
    j[nlohmann::json::json_pointer(path)] = v;
    return error_of(j);
  };
  // A tool whose body lies beside the bin: its path never crosses the soil.
  const std::string offset = plate_stl("plate_offset", 0.40, 0.50, 0.2);
  const std::string miss = with("/tool/y", 0.15, offset);
  EXPECT_NE(miss.find("bin.json: tool.y: the tool (y from 0.550000 m to 0.650000 m) misses the bin"), std::string::npos) << miss;
  EXPECT_NE(with("/tool/y", 0.02).find("bin.json: tool.y: the tool (y from -0.030000 m to 0.070000 m) crosses a side wall"),
            std::string::npos);
  // A start with the front past the soil face leaves the tool inside the packing.
  const std::string inside = with("/tool/x_start", 0.05);
  EXPECT_NE(inside.find("bin.json: tool.x_start: the tool's front starts 0.050000 m inside the packing"), std::string::npos) << inside;
  EXPECT_NE(with("/tool/x_start", -5.0).find("bin.json: tool.x_start:"), std::string::npos);
  // Deeper than the pour can fill (400 balls reach at most 0.2567 m), or than the tool is tall.
  const std::string deep = with("/depth_m", 0.26, plate_stl("plate_tall", -0.05, 0.05, 0.3));
  EXPECT_NE(deep.find("bin.json: depth_m: the tool's lowest point (0.260000 m deep) would lie below the soil"), std::string::npos) << deep;
  EXPECT_NE(with("/depth_m", 0.25).find("bin.json: depth_m: the tool is only 0.200000 m tall"), std::string::npos);
  EXPECT_NE(with("/depth_m", 0.12, plate_stl("plate_short", -0.05, 0.05, 0.1)).find("bin.json: depth_m: the tool is only 0.100000 m tall"),
            std::string::npos);
  EXPECT_EQ(with("/depth_m", 0.255, plate_stl("plate_tall", -0.05, 0.05, 0.3)), "");  // just above the bound
  // Packing keys.
  EXPECT_NE(with("/packing/method", "rain").find("bin.json: packing.method: expected \"grow\" or \"pour\""), std::string::npos);
  EXPECT_NE(with("/packing/count", 3000).find("bin.json: packing.count: the poured balls would fill"), std::string::npos);
  EXPECT_NE(with("/packing/count", 0).find("packing.count"), std::string::npos);
  nlohmann::json grown = poured_bin(mesh);
  grown["packing"] = {{"method", "grow"}, {"count", 100}};
  EXPECT_NE(error_of(grown).find("bin.json: packing.count: only a pour takes a ball count"), std::string::npos);
  EXPECT_NE(with("/tool/mesh_file", "/no/such/tool.stl", "").find("bin.json: tool.mesh_file"), std::string::npos);
}

TEST(SoilBinOwnBin, PouredBinRunsWithAMeshTool) {
  const std::string mesh = plate_stl("plate_run", -0.05, 0.05, 0.2);
  nlohmann::json j = poured_bin(mesh);
  j["numerics"] = {{"settle_time_s", 0.8}, {"samples", 100}};
  const SoilBinSpec s = soil_bin_spec_from_json(j, "bin.json");
  const SoilBinResult r = run_soil_bin(s);
  EXPECT_EQ(r.balls, 400u);
  // Settled below the loosest bound and above the densest (36 % porosity) fill.
  EXPECT_LT(r.surface_z, expected_soil_surface(s));
  EXPECT_GT(r.surface_z, 400.0 * mean_volume_20_26() / (0.64 * 0.6 * 0.3));
  EXPECT_DOUBLE_EQ(r.c_damping, 5.0);
  ASSERT_FALSE(r.tip_x.empty());
  EXPECT_NEAR(r.tip_x.front(), -0.03 + 1.5 * r.dt * static_cast<double>(r.cut_steps / 100), 1e-9);
  double peak = 0.0;
  for (double d : r.draft) peak = std::max(peak, d);
  EXPECT_GT(peak, 0.0);  // the plate met the soil
}
