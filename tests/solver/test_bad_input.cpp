// Bad input: each case is one clear error naming the file and the field, never a crash.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "scratch_dir.hpp"
#include "small_scenario.hpp"
#include "tilth/solver/scenario.hpp"
#include "tilth/solver/stl.hpp"

using namespace tilth::solver;
using nlohmann::json;

namespace {

// One scratch directory per process: the same name is the same file.
std::string temp_path(const std::string& name) {
  static const std::filesystem::path dir = tilth::testing_support::scratch_dir("bad");
  return (dir / name).string();
}

// Expects `f` to throw a std::exception whose message contains every string of `parts`.
template <class F>
void expect_error(F&& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one mentioning " << *parts.begin();
  } catch (const std::exception& e) {
    const std::string msg = e.what();
    for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' missing in: " << msg;
  }
}

void parse(const json& j) { (void)parse_scenario(j, "bad.json"); }

}  // namespace

TEST(BadInput, MalformedJsonNamesTheFile) {
  const std::string path = temp_path("malformed.json");
  { std::ofstream(path) << "{\"name\": \"x\", \"contact\": {\"kn\": 1e4,,}"; }
  expect_error([&] { load_scenario(path); }, {path, "malformed JSON"});
  std::filesystem::remove(path);
  expect_error([&] { load_scenario(temp_path("missing.json")); }, {"missing.json", "cannot open"});
}

TEST(BadInput, UnknownFieldsAreRejected) {
  json j = small_soilbin_json(1);
  j["contact"]["kn_typo"] = 1.0;
  expect_error([&] { parse(j); }, {"bad.json", "contact.kn_typo", "unknown field"});
  j = small_soilbin_json(1);
  j["speed"] = 2.0;
  expect_error([&] { parse(j); }, {"bad.json", "speed", "unknown field"});
  j = small_soilbin_json(1);
  j["stages"][0]["stepz"] = 3;
  expect_error([&] { parse(j); }, {"stages[0].stepz", "unknown field"});
}

TEST(BadInput, NonPositiveRadiusDensityStiffness) {
  json j = small_soilbin_json(1);
  j["insert"][0]["sizes"]["r_min"] = -0.001;
  expect_error([&] { parse(j); }, {"bad.json", "insert[0].sizes.r_min", "> 0"});
  j = small_soilbin_json(1);
  j["insert"][0]["sizes"] = {{"kind", "discrete"}, {"radii", {0.01, 0.0}}, {"mass_fractions", {0.5, 0.5}}};
  expect_error([&] { parse(j); }, {"insert[0].sizes.radii[1]", "> 0"});
  j = small_soilbin_json(1);
  j["insert"][0]["density"] = 0;
  expect_error([&] { parse(j); }, {"insert[0].density", "> 0"});
  j = small_soilbin_json(1);
  j["contact"]["kn"] = -5.0;
  expect_error([&] { parse(j); }, {"contact.kn", "> 0"});
  j = small_soilbin_json(1);
  j["walls"][1]["material"] = {{"kn", 1e4}, {"ks", 0.0}};
  expect_error([&] { parse(j); }, {"walls[1].material.ks", "> 0"});
  j = small_soilbin_json(1);
  j["contact"]["kn"] = "stiff";
  expect_error([&] { parse(j); }, {"contact.kn", "expected a number"});
  // The library API rejects them too.
  Balls b;
  expect_error([&] { b.add(Vec3::Zero(), 0.0, 2000.0); }, {"radius", "> 0"});
  expect_error([&] { b.add(Vec3::Zero(), 0.01, -1.0); }, {"density", "> 0"});
}

TEST(BadInput, TimeStepAboveTheStableLimit) {
  json j = small_soilbin_json(1);
  j["dt"] = 5e-3;  // the balls' sqrt(m/k) is ~1e-3 s
  expect_error([&] { build_system(parse_scenario(j, "bad.json")); }, {"bad.json", "dt", "above the stable limit"});
  j["dt"] = -1e-5;
  expect_error([&] { parse(j); }, {"bad.json", "dt", "> 0"});
}

TEST(BadInput, UnparsableStl) {
  const std::string path = temp_path("broken.stl");
  { std::ofstream(path) << "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 oops\n"; }
  expect_error([&] { load_stl(path); }, {path, "facet 0"});
  { std::ofstream(path) << "this is not an STL file at all"; }
  expect_error([&] { load_stl(path); }, {path});
  {  // binary STL whose header promises more triangles than the file holds
    std::ofstream f(path, std::ios::binary);
    char header[80] = {};
    f.write(header, 80);
    const std::uint32_t n = 10;
    f.write(reinterpret_cast<const char*>(&n), 4);
    const char tri[50] = {};
    f.write(tri, 50);
  }
  expect_error([&] { load_stl(path); }, {path, "truncated binary STL"});
  {  // a degenerate triangle
    std::ofstream(path) << "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 2 0 0\n"
                           "  endloop\n endfacet\nendsolid x\n";
  }
  expect_error([&] { load_stl(path); }, {path, "degenerate"});
  expect_error([&] { load_stl(temp_path("no_such.stl")); }, {"no_such.stl", "cannot open"});
  // and through a scenario, with the file named
  json j = small_soilbin_json(1);
  j["walls"][1].erase("generator");
  j["walls"][1]["stl"] = path;
  expect_error([&] { parse(j); }, {path, "degenerate"});
  std::filesystem::remove(path);
}

TEST(BadInput, StlRoundTripsAsciiAndBinary) {
  // The loader accepts what make_tool_stl.py writes (ASCII) and the binary form of the same mesh.
  const std::string path = temp_path("tool.stl");
  json j = small_soilbin_json(1);
  const Scenario sc = parse_scenario(j, "ok.json");
  const TriangleMesh& tool = sc.walls.back().wall.mesh;
  save_stl_ascii(tool, path);
  const TriangleMesh a = load_stl(path);
  EXPECT_EQ(a.triangles.size(), tool.triangles.size());
  EXPECT_EQ(a.vertices.size(), tool.vertices.size());
  {
    std::ofstream f(path, std::ios::binary);
    char header[80] = "solid but binary";
    f.write(header, 80);
    const auto n = static_cast<std::uint32_t>(tool.triangles.size());
    f.write(reinterpret_cast<const char*>(&n), 4);
    for (const auto& t : tool.triangles) {
      float rec[12] = {};
      for (int v = 0; v < 3; ++v)
        for (int c = 0; c < 3; ++c) rec[3 + 3 * v + c] = static_cast<float>(tool.vertices[t[v]][c]);
      f.write(reinterpret_cast<const char*>(rec), 48);
      const char attr[2] = {};
      f.write(attr, 2);
    }
  }
  const TriangleMesh b = load_stl(path);
  EXPECT_EQ(b.triangles.size(), tool.triangles.size());
  EXPECT_EQ(b.edge_count(), tool.edge_count());
  std::filesystem::remove(path);
}
