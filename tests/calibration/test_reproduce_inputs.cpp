// Bad input and interruption: a missing or modified data file is named (with the reason) before
// any simulation; an interrupted reproduction resumed from its run store redoes no finished run
// and reaches the same result as an uninterrupted one.
#include <gtest/gtest.h>

#include <fstream>

#include "test_reproduce_support.hpp"
#include "tilth/calibration/reproduce/pipeline.hpp"
#include "tilth/calibration/run_store.hpp"

using namespace tilth::calibration;
namespace fs = std::filesystem;

namespace {

// Counts executed simulations; `fail_after` > 0 simulates a kill: after that many batches have
// run (and been stored by the inner executor) the next batch throws.
class Interrupting final : public Executor {
 public:
  Interrupting(Executor& inner, int fail_after) : inner_(inner), left_(fail_after) {}
  std::vector<SimulationResult> run(const std::vector<SimulationRequest>& batch) override {
    if (left_ == 0) throw std::runtime_error("interrupted (test)");
    if (left_ > 0) --left_;
    ++batches_;
    return inner_.run(batch);
  }
  int batches() const { return batches_; }
  std::size_t simulations_run() const override { return inner_.simulations_run(); }
  std::size_t cache_hits() const override { return inner_.cache_hits(); }

 private:
  Executor& inner_;
  int left_;
  int batches_ = 0;
};

std::string what_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(ReproduceInputs, MissingDataFileIsNamedBeforeAnyRun) {
  const auto dir = reprotest::temp_dir("missing");
  const auto plan = load_plan(reprotest::scratch_standin(dir));
  fs::remove(dir / "reference" / "standin_triaxial.json");
  auto inner = reprotest::executor();
  Interrupting exec(*inner, 0);  // any simulation would throw "interrupted"
  ReproduceOptions o;
  o.out_dir = (dir / "out").string();
  o.progress.quiet = true;
  const std::string msg = what_of([&] { run_reproduction(plan, exec, o); });
  EXPECT_NE(msg.find("standin_triaxial.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing"), std::string::npos) << msg;
}

TEST(ReproduceInputs, ModifiedDataFileIsNamedWithBothChecksums) {
  const auto dir = reprotest::temp_dir("modified");
  const auto plan_path = reprotest::scratch_standin(dir);
  const auto plan = load_plan(plan_path);
  const auto file = dir / "reference" / "standin_soil_bin.json";
  const std::string before = sha256_file(file.string());
  {
    std::ofstream(file, std::ios::app) << " ";  // one extra byte: same JSON, different file
  }
  const std::string after = sha256_file(file.string());
  const std::string msg = what_of([&] { verify_plan_files(plan); });
  EXPECT_NE(msg.find("standin_soil_bin.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("modified"), std::string::npos) << msg;
  EXPECT_NE(msg.find(before), std::string::npos) << msg;
  EXPECT_NE(msg.find(after), std::string::npos) << msg;
  // After an intended change, refreshing the checksums makes the plan accept it.
  EXPECT_EQ(refresh_plan_checksums(plan_path), 1);
  EXPECT_NO_THROW(verify_plan_files(load_plan(plan_path)));
}

TEST(ReproduceInputs, BadPlanNamesTheField) {
  const auto dir = reprotest::temp_dir("badplan");
  const auto plan_path = reprotest::scratch_standin(dir);
  auto doc = read_json_file(plan_path);
  doc["static"]["free"] = {"E_c", "no_such_parameter"};
  doc["datasets"][0].erase("sha256");
  doc["uncertainty"] = {{"birge_ratio", "yes"}};
  doc["diagnosis"]["add"] = "moon_phase";  // a misspelt effect fails with the plan, before any stage
  // A bad stage optimiser fails with the plan too, not after the stages before it have run.
  doc["dynamic"]["optimiser"] = {{"method", "lmx"}};
  doc["optimiser"] = {{"method", "bobyqa"}, {"max_evaluations", -3}};
  std::ofstream(plan_path) << doc.dump(2);
  const std::string msg = what_of([&] { load_plan(plan_path); });
  // The uncertainty block is checked with the plan (naming the plan), not first by a stage's job.
  EXPECT_NE(msg.find("uncertainty.birge_ratio"), std::string::npos) << msg;
  EXPECT_NE(msg.find(plan_path), std::string::npos) << msg;
  EXPECT_NE(msg.find("static.free"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no_such_parameter"), std::string::npos) << msg;
  EXPECT_NE(msg.find("datasets[0].sha256"), std::string::npos) << msg;
  EXPECT_NE(msg.find("diagnosis.add"), std::string::npos) << msg;
  EXPECT_NE(msg.find("moon_phase"), std::string::npos) << msg;
  EXPECT_NE(msg.find("dynamic.optimiser.method"), std::string::npos) << msg;
  EXPECT_NE(msg.find("lmx"), std::string::npos) << msg;
  EXPECT_NE(msg.find("optimiser.max_evaluations"), std::string::npos) << msg;
}

TEST(ReproduceInputs, InterruptedRunResumesWithoutRedoingFinishedRuns) {
  const auto dir = reprotest::temp_dir("resume");
  const auto plan = load_plan(reprotest::scratch_standin(dir));
  ReproduceOptions o;
  o.progress.quiet = true;

  // Uninterrupted reference.
  o.out_dir = (dir / "full").string();
  auto full_exec = reprotest::executor((dir / "full" / "store").string());
  const Reproduction full = run_reproduction(plan, *full_exec, o);
  const std::size_t total = full_exec->simulations_run();
  ASSERT_GT(total, 20u);

  // Interrupted in the middle of the dynamic stage's work (after 40 batches).
  o.out_dir = (dir / "cut").string();
  const std::string store = (dir / "cut" / "store").string();
  {
    auto inner = reprotest::executor(store);
    Interrupting exec(*inner, 40);
    EXPECT_THROW(run_reproduction(plan, exec, o), std::runtime_error);
  }
  const std::size_t finished = RunStore(store, true).size();
  ASSERT_GT(finished, 0u);
  ASSERT_LT(finished, total);

  // Without --resume the store is refused; with it no finished run is redone.
  EXPECT_THROW(reprotest::executor(store, false), std::runtime_error);
  auto resumed_exec = reprotest::executor(store, true);
  const Reproduction resumed = run_reproduction(plan, *resumed_exec, o);
  EXPECT_EQ(resumed_exec->simulations_run(), total - finished);
  EXPECT_EQ(resumed.report["parameters"], full.report["parameters"]);
  EXPECT_EQ(resumed.report["draft"], full.report["draft"]);
}

// The stand-in plan's "add": "best" refits two effects (the diagnosis leaves tool friction's order
// against the damping line unsettled). A kill inside the second refit, the last stage there is,
// must lose none of the first's runs, and the resumed reproduction must end on the same kept effect,
// the same runner-up figures and the same report as an uninterrupted one.
TEST(ReproduceInputs, InterruptedInTheLastAddedRefitResumesToTheSameChoice) {
  const auto dir = reprotest::temp_dir("resume_best");
  const auto plan = load_plan(reprotest::scratch_standin(dir));
  ReproduceOptions o;
  o.progress.quiet = true;

  o.out_dir = (dir / "full").string();
  auto full_inner = reprotest::executor((dir / "full" / "store").string());
  Interrupting counting(*full_inner, -1);
  const Reproduction full = run_reproduction(plan, counting, o);
  const std::size_t total = full_inner->simulations_run();
  ASSERT_FALSE(full.also_refitted.empty()) << "the stand-in's best refits more than one effect";
  ASSERT_GT(counting.batches(), 4);

  o.out_dir = (dir / "cut").string();
  const std::string store = (dir / "cut" / "store").string();
  {
    auto inner = reprotest::executor(store);
    Interrupting exec(*inner, counting.batches() - 2);  // two batches before the end: the last refit
    EXPECT_THROW(run_reproduction(plan, exec, o), std::runtime_error);
  }
  const std::size_t finished = RunStore(store, true).size();
  ASSERT_LT(finished, total);

  auto resumed_exec = reprotest::executor(store, true);
  const Reproduction resumed = run_reproduction(plan, *resumed_exec, o);
  EXPECT_EQ(resumed_exec->simulations_run(), total - finished) << "no finished run is redone";
  EXPECT_EQ(resumed.report["parameters"], full.report["parameters"]);
  EXPECT_EQ(resumed.report["draft"], full.report["draft"]);
  EXPECT_EQ(resumed.report["also_refitted"], full.report["also_refitted"]);
  EXPECT_EQ(resumed.effect, full.effect);
}

}  // namespace
