// Same seed + thread count -> bit-identical; 1 and 2 threads agree to round-off; a run split at an
// HDF5 checkpoint ends bit-identical to the unsplit run.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <unistd.h>
#include <filesystem>
#include <string>

#include "scratch_dir.hpp"
#include "small_scenario.hpp"
#include "tilth/solver/checkpoint.hpp"
#include "tilth/solver/scenario.hpp"

using namespace tilth::solver;

namespace {

System make(int threads) { return build_system(parse_scenario(small_soilbin_json(threads), "small.json")); }

// Positions and velocities in id order.
std::vector<double> state(const System& s) {
  std::vector<double> out(6 * s.balls.size());
  for (std::size_t i = 0; i < s.balls.size(); ++i) {
    const std::size_t k = s.balls.id[i];
    for (int c = 0; c < 3; ++c) {
      out[6 * k + c] = s.balls.x[i][c];
      out[6 * k + 3 + c] = s.balls.v[i][c];
    }
  }
  return out;
}

// One scratch directory per process: the same name is the same file.
std::string temp_path(const std::string& name) {
  static const std::filesystem::path dir = tilth::testing_support::scratch_dir("determinism");
  return (dir / name).string();
}

constexpr int kSteps = 1500;

}  // namespace

TEST(Determinism, SameSeedAndThreadsIsBitIdentical) {
  for (int threads : {1, 2}) {
    System a = make(threads), b = make(threads);
    a.run(kSteps);
    b.run(kSteps);
    ASSERT_GT(a.rebuilds(), 3);  // includes re-sorts (every 3 rebuilds)
    EXPECT_TRUE(state(a) == state(b)) << "threads=" << threads;
    EXPECT_TRUE(a.walls.back().force == b.walls.back().force);
    EXPECT_GT(a.touching_pairs(), 300u);  // a real packing, the tool cutting it
  }
}

TEST(Determinism, OneAndTwoThreadsAgreeToRoundOff) {
  System a = make(1), b = make(2);
  a.run(300);
  b.run(300);
  const auto sa = state(a), sb = state(b);
  double worst = 0.0;
  for (std::size_t k = 0; k < sa.size(); k += 6)
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(sa[k + c] - sb[k + c]));
  EXPECT_LT(worst, 1e-9);  // metres; the balls are 6-8 mm
}

TEST(Checkpoint, SplitRunEndsBitIdentical) {
  for (int threads : {1, 2}) {
    System whole = make(threads);
    whole.run(kSteps);
    System first = make(threads);
    first.run(kSteps / 3);
    const std::string path = temp_path("split.h5");
    save_checkpoint(first, path);
    System second;
    load_checkpoint(second, path);
    EXPECT_EQ(second.step_count(), kSteps / 3);
    second.run(kSteps - kSteps / 3);
    std::filesystem::remove(path);
    EXPECT_EQ(second.step_count(), whole.step_count());
    EXPECT_TRUE(state(second) == state(whole)) << "threads=" << threads;
    EXPECT_TRUE(second.walls.back().force == whole.walls.back().force);
    EXPECT_TRUE(second.walls.back().position == whole.walls.back().position);
    EXPECT_EQ(second.time(), whole.time());
  }
}

TEST(Checkpoint, MissingOrTruncatedFileIsAClearError) {
  System s;
  const std::string missing = temp_path("does_not_exist.h5");
  try {
    load_checkpoint(s, missing);
    FAIL() << "no error for a missing checkpoint";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  System a = make(1);
  a.run(10);
  const std::string path = temp_path("trunc.h5");
  save_checkpoint(a, path);
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size / 2);
  try {
    load_checkpoint(s, path);
    FAIL() << "no error for a truncated checkpoint";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  // a text file is not a checkpoint either
  { std::ofstream(path) << "hello"; }
  EXPECT_THROW(load_checkpoint(s, path), std::runtime_error);
  std::filesystem::remove(path);
}
