// The run store keeps every field of a run exactly, serves identical requests from the cache,
// refuses to reuse a non-empty store without resume, and survives damaged entries.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "../../calibration/src/store/hdf5_util.hpp"
#include "scratch_dir.hpp"
#include "tilth/calibration/run_store.hpp"
#include "tilth/solver/stable_hash.hpp"

namespace fs = std::filesystem;
using namespace tilth::calibration;

namespace {

fs::path fresh_dir(const std::string& name) {
  fs::path d = tilth::testing_support::scratch_path("store_" + name);
  fs::remove_all(d);
  return d;
}

SimulationRequest sample_request(double e_c) {
  SimulationRequest r;
  r.simulator = "dem.shear_box";
  r.scenario = {{"normal_stress_Pa", 50e3}, {"fidelity", "reduced"}, {"label", "a/b %c"}};
  r.parameters = {{"E_c", e_c}, {"mu", 0.5}, {"pb_tau", 1.0 / 3.0}};
  r.seed = 0xfedcba9876543210ull;
  return r;
}

SimulationResult sample_result() {
  SimulationResult r;
  r.ok = true;
  r.observables["peak_shear_Pa"] = {31234.56789012345, 120.25};
  r.observables["porosity"] = {0.3812, 0.0};
  r.series["shear_stress_Pa"] = {0.0, 1.5e3, 2.25e4, 3.1e4, 2.9e4};
  r.series["odd/name%x"] = {1.0};
  r.series["empty"] = {};
  r.wall_s = 12.5;
  r.solver_version = "0.1.0";
  return r;
}

}  // namespace

TEST(RunStore, RoundTripKeepsEveryFieldExactly) {
  const fs::path dir = fresh_dir("roundtrip");
  const SimulationRequest req = sample_request(1e8);
  const SimulationResult res = sample_result();
  {
    RunStore store(dir.string(), false);
    store.put(req, res, "2026-01-02T03:04:05Z");
  }
  EXPECT_TRUE(fs::exists(dir / "runs" / (req.key() + ".h5")));
  RunStore store(dir.string(), true);
  ASSERT_EQ(store.size(), 1u);
  const auto runs = store.runs();
  EXPECT_EQ(runs[0].key, req.key());
  EXPECT_EQ(runs[0].request, req.to_json());
  EXPECT_EQ(runs[0].timestamp, "2026-01-02T03:04:05Z");
  const SimulationResult& got = runs[0].result;
  EXPECT_TRUE(got.ok);
  EXPECT_EQ(got.error, "");
  EXPECT_EQ(got.wall_s, 12.5);
  EXPECT_EQ(got.solver_version, "0.1.0");
  ASSERT_EQ(got.observables.size(), 2u);
  EXPECT_EQ(got.observables.at("peak_shear_Pa").value, 31234.56789012345);  // bit-exact
  EXPECT_EQ(got.observables.at("peak_shear_Pa").std_error, 120.25);
  EXPECT_EQ(got.series, res.series);
}

TEST(RunStore, FailedRunIsRecordedButNotServed) {
  const fs::path dir = fresh_dir("failed");
  RunStore store(dir.string(), false);
  SimulationResult failed;
  failed.ok = false;
  failed.error = "specimen did not settle";
  store.put(sample_request(2e8), failed);
  EXPECT_EQ(store.size(), 1u);
  EXPECT_FALSE(store.find(sample_request(2e8)).has_value());
  RunStore reopened(dir.string(), true);
  ASSERT_EQ(reopened.size(), 1u);
  EXPECT_EQ(reopened.runs()[0].result.error, "specimen did not settle");
}

TEST(RunStore, FindServesOnlyTheIdenticalRequest) {
  const fs::path dir = fresh_dir("find");
  RunStore store(dir.string(), false);
  store.put(sample_request(1e8), sample_result());
  const auto hit = store.find(sample_request(1e8));
  ASSERT_TRUE(hit.has_value());
  EXPECT_TRUE(hit->from_cache);
  EXPECT_EQ(hit->observables.at("porosity").value, 0.3812);
  EXPECT_FALSE(store.find(sample_request(1e8 * (1 + 1e-15))).has_value());
  SimulationRequest other_seed = sample_request(1e8);
  other_seed.seed = 1;
  EXPECT_FALSE(store.find(other_seed).has_value());
}

TEST(RunStore, NonEmptyStoreWithoutResumeIsAnErrorNamingTheFix) {
  const fs::path dir = fresh_dir("noresume");
  { RunStore(dir.string(), false).put(sample_request(1e8), sample_result()); }
  try {
    RunStore again(dir.string(), false);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(RunStore(dir.string(), true));
  // An empty directory is not "non-empty": no resume needed.
  const fs::path empty = fresh_dir("empty");
  fs::create_directories(empty);
  EXPECT_NO_THROW(RunStore(empty.string(), false));
}

TEST(RunStore, CorruptTruncatedAndStaleEntriesAreReportedByNameAndSetAside) {
  const fs::path dir = fresh_dir("corrupt");
  const SimulationRequest a = sample_request(1e8), b = sample_request(2e8), c = sample_request(3e8);
  {
    RunStore store(dir.string(), false);
    store.put(a, sample_result());
    store.put(b, sample_result());
    store.put(c, sample_result());
  }
  const fs::path runs = dir / "runs";
  // b: truncated to half its size (a copy cut short); c: one byte flipped inside the data.
  const fs::path fb = runs / (b.key() + ".h5"), fc = runs / (c.key() + ".h5");
  fs::resize_file(fb, fs::file_size(fb) / 2);
  {
    std::ifstream in(fc, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto pos = bytes.find("dem.shear_box\"");
    ASSERT_NE(pos, std::string::npos);
    bytes[pos + 2] = 'X';
    std::ofstream out(fc, std::ios::binary | std::ios::trunc);
    out << bytes;
  }
  // A writer killed before its rename leaves a temporary file.
  { std::ofstream(runs / (".tmp-" + a.key() + "-1-0.h5")) << "partial"; }
  // Garbage under a run name.
  { std::ofstream(runs / "00000000deadbeef.h5") << "not hdf5 at all"; }

  RunStore store(dir.string(), true);
  EXPECT_EQ(store.size(), 1u);
  EXPECT_TRUE(store.find(a).has_value());
  EXPECT_FALSE(store.find(b).has_value());
  EXPECT_FALSE(store.find(c).has_value());
  auto corrupt = store.corrupt_entries();
  std::sort(corrupt.begin(), corrupt.end());
  std::vector<std::string> expected = {b.key() + ".h5", c.key() + ".h5", "00000000deadbeef.h5"};
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(corrupt, expected);
  EXPECT_EQ(store.stale_temporaries_removed(), 1u);
  EXPECT_TRUE(fs::exists(dir / "corrupt" / (b.key() + ".h5")));
  EXPECT_FALSE(fs::exists(runs / (b.key() + ".h5")));
  // Rerunning b rewrites it; the next open is clean.
  store.put(b, sample_result());
  RunStore clean(dir.string(), true);
  EXPECT_TRUE(clean.corrupt_entries().empty());
  EXPECT_EQ(clean.size(), 2u);
}

TEST(RunStore, ReadRunFileNamesTheFile) {
  const fs::path dir = fresh_dir("named");
  fs::create_directories(dir);
  const fs::path bad = dir / "x.h5";
  { std::ofstream(bad) << "nope"; }
  try {
    RunStore::read_run_file(bad.string());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos);
  }
}

// A DEM run's chaos depends on its thread count, so a run made on 2 threads is not the run a
// 1-thread request asks for, and the other way round.
TEST(RunStore, ARunIsServedOnlyAtTheThreadCountItRanWith) {
  const fs::path dir = fresh_dir("threads");
  const SimulationRequest req = sample_request(1e8);
  {
    RunStore store(dir.string(), false);
    store.put(req, sample_result(), "2026-01-02T03:04:05Z", 2);
    EXPECT_TRUE(store.find(req, 2).has_value());
    EXPECT_FALSE(store.find(req, 1).has_value());
    EXPECT_FALSE(store.find(req, 4).has_value());
  }
  EXPECT_NE(req.key(2), req.key(1));
  EXPECT_TRUE(fs::exists(dir / "runs" / (req.key(2) + ".h5")));
  RunStore reopened(dir.string(), true);
  ASSERT_EQ(reopened.runs().size(), 1u);
  EXPECT_EQ(reopened.runs()[0].threads, 2);
  EXPECT_TRUE(reopened.find(req, 2).has_value());
  EXPECT_FALSE(reopened.find(req).has_value());
}

// Stores written before thread counts were recorded (format 1: no "threads" attribute, a checksum
// without it) stay readable and verified, but their entries are never served: the thread count a
// run's chaos depends on is unknown, so it is rerun (and stored again in format 2).
TEST(RunStore, AFormatOneEntryIsReadButNeverServed) {
  namespace h5 = tilth::calibration::h5;
  const fs::path dir = fresh_dir("format1");
  const SimulationRequest req = sample_request(1e8);
  { RunStore(dir.string(), false).put(req, sample_result(), "2026-01-02T03:04:05Z"); }
  const fs::path file = dir / "runs" / (req.key() + ".h5");
  {  // Rewrite the entry as the previous build wrote it.
    const StoredRun run = RunStore::read_run_file(file.string());
    const std::string legacy_checksum = tilth::solver::hex16(tilth::solver::fnv1a(
        run.key + "\n" + run.request.dump() + "\n" + run.result.to_json().dump() + "\n" + run.timestamp));
    h5::Handle f(H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    ASSERT_GE(f.get(), 0);
    ASSERT_GE(H5Adelete(f.get(), "threads"), 0);
    ASSERT_GE(H5Adelete(f.get(), "format"), 0);
    ASSERT_GE(H5Adelete(f.get(), "checksum"), 0);
    h5::write_int64_attr(f.get(), "format", 1);
    h5::write_string_attr(f.get(), "checksum", legacy_checksum);
  }
  RunStore store(dir.string(), true);
  EXPECT_TRUE(store.corrupt_entries().empty());
  ASSERT_EQ(store.size(), 1u);
  EXPECT_EQ(store.runs()[0].threads, 0);
  EXPECT_FALSE(store.find(req, 1).has_value());
  EXPECT_FALSE(store.find(req, 2).has_value());
  // Rerun and stored again, the entry is format 2 and served at its thread count.
  store.put(req, sample_result(), "2026-01-02T03:04:05Z", 1);
  EXPECT_TRUE(store.find(req, 1).has_value());
  RunStore reopened(dir.string(), true);
  ASSERT_EQ(reopened.size(), 1u);
  EXPECT_EQ(reopened.runs()[0].threads, 1);
  EXPECT_TRUE(reopened.find(req, 1).has_value());
}
