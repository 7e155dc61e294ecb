// A scenario (or soil bin) whose ball count or insertion box needs more memory than the machine has is refused
// before anything is allocated, with one error naming the file, the field, the need and what is
// available. The absurd cases here would take petabytes: were the check missing, insertion would
// throw std::bad_alloc (or be killed), never this message.
#include <gtest/gtest.h>

#include <string>

#include "small_scenario.hpp"
#include "tilth/solver/memory_budget.hpp"
#include "tilth/solver/scenario.hpp"
#include "tilth/solver/scenarios/soil_bin.hpp"

using namespace tilth::solver;
using nlohmann::json;

namespace {

// The message of the std::invalid_argument `f` throws ("" when it throws none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

void expect_names(const std::string& msg, std::initializer_list<std::string> parts) {
  ASSERT_FALSE(msg.empty()) << "no error";
  for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' missing in: " << msg;
}

}  // namespace

TEST(MemoryBudget, AbsurdBallCountIsRefusedNamingTheField) {
  json j = small_soilbin_json(1);
  j["insert"][0]["count"] = 1000000000000LL;  // 1e12 balls
  const std::string msg = error_of([&] { (void)parse_scenario(j, "huge.json"); });
  expect_names(msg, {"huge.json", "insert[0].count", "1000000000000 balls", "memory available", "TiB"});
}

TEST(MemoryBudget, AbsurdInsertionBoxIsRefusedNamingTheField) {
  json j = small_soilbin_json(1);
  // 100 km on a side at 16 mm cells: ~2.4e20 grid cells for 1000 balls.
  j["walls"][0]["hi"] = {1e5, 1e5, 1e5};
  j["insert"][0]["hi"] = {1e5, 1e5, 1e5};
  const std::string msg = error_of([&] { (void)parse_scenario(j, "wide.json"); });
  expect_names(msg, {"wide.json", "insert[0].hi", "cell grid", "memory available"});
}

TEST(MemoryBudget, BuildSystemRefusesBeforeInserting) {
  // A Scenario made in code skips the file's parse, so build_system checks again (at the thread
  // count the run uses) before the insertion allocates its radii.
  Scenario sc = parse_scenario(small_soilbin_json(1), "small.json");
  sc.inserts[0].count = 1000000000000ULL;
  const std::string msg = error_of([&] { (void)build_system(sc, 2); });
  expect_names(msg, {"small.json", "insert[0].count", "at 2 threads"});
}

TEST(MemoryBudget, NeedIsComparedWithTheGivenAvailableMemory) {
  const Scenario sc = parse_scenario(small_soilbin_json(1), "small.json");  // 1000 balls: accepted here
  const double need = 1000 * bytes_per_ball(1);
  EXPECT_NO_THROW(check_scenario_memory(sc, 1, 2.0 * need));
  const std::string msg = error_of([&] { check_scenario_memory(sc, 1, 0.5 * need); });
  expect_names(msg, {"small.json", "insert[0].count", "1000 balls", format_bytes(0.5 * need) + " of memory available"});
  // Every thread keeps its own force buffers, so more threads need more per ball.
  EXPECT_GT(bytes_per_ball(8), bytes_per_ball(1));
  EXPECT_GT(available_memory_bytes(), 0.0);
}

TEST(MemoryBudget, BytesAreWrittenInBinaryUnits) {
  EXPECT_EQ(format_bytes(512), "512.0 B");
  EXPECT_EQ(format_bytes(1536), "1.5 KiB");
  EXPECT_EQ(format_bytes(3.0 * 1024 * 1024 * 1024), "3.0 GiB");
}

TEST(MemoryBudget, SoilBinTooBigIsRefusedBeforeTheSpecimen) {
  // A grown packing's count follows the bin: 10 km x 1 km x 10 m of balls.
  nlohmann::json grown = {{"fidelity", "reduced"}, {"bin", {{"length", 1e4}, {"width", 1e3}, {"height", 10.0}}}};
  std::string msg = error_of([&] { (void)soil_bin_spec_from_json(grown, "bin.json"); });
  expect_names(msg, {"bin.json: bin: ", "balls need about", "memory available"});
  nlohmann::json poured = {{"fidelity", "reduced"}, {"packing", {{"method", "pour"}, {"count", 1000000000000LL}}}};
  msg = error_of([&] { (void)soil_bin_spec_from_json(poured, "bin.json"); });
  expect_names(msg, {"bin.json: packing.count: 1000000000000 balls", "memory available"});
}
