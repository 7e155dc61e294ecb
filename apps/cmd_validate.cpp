// tilth validate FILE...: checks data sets and job files, listing every fault with file and field.
#include <iostream>

#include "command.hpp"
#include "tilth/calibration/builtin_simulators.hpp"
#include "tilth/calibration/data/dataset.hpp"
#include "tilth/calibration/fit/fit.hpp"
#include "tilth/calibration/fit/job.hpp"
#include "tilth/calibration/models/scenario_check.hpp"

namespace {
using namespace tilth::calibration;

int validate_files(const std::vector<std::string>& files) {
  register_builtin_simulators();
  int bad = 0;
  for (const auto& file : files) {
    std::vector<Fault> faults;
    std::string what;
    try {
      const auto doc = read_json_file(file);
      switch (detect_document_kind(doc)) {
        case DocumentKind::dataset:
          if (doc.value("kind", std::string()) == "paper_reference") {
            what = "paper reference values (not a data set to fit; not checked as one)";
            break;
          }
          faults = validate_dataset(doc, file);
          what = "data set, " + std::to_string(doc.value("points", nlohmann::json::array()).size()) + " entries";
          break;
        case DocumentKind::job:
          faults = validate_job(doc, file);
          // Then what each simulator checks of its scenarios before any run (tool pose, depth).
          if (faults.empty()) {
            const Job job = job_from_json(doc, file);
            faults = check_job_scenarios(job, file);
            // And what `tilth fit` refuses before its first run: an emulator design or budget too
            // small for the stage's free parameters.
            try {
              check_emulator_budgets(job);
            } catch (const std::invalid_argument& e) {
              // "job 'PATH': FIELD: what" → the fault at FIELD of this file.
              std::string m = e.what();
              const std::string prefix = "job '" + job.path + "': ";
              if (m.rfind(prefix, 0) == 0) m = m.substr(prefix.size());
              const auto colon = m.find(": ");
              if (colon == std::string::npos) faults.push_back({file, "", m});
              else faults.push_back({file, m.substr(0, colon), m.substr(colon + 2)});
            }
          }
          what = "job";
          break;
        case DocumentKind::unknown:
          faults.push_back({file, "", "neither a data set (kind, provenance, units, points) nor a job (datasets, parameters)"});
      }
    } catch (const InputError& e) {
      faults = e.faults();
    }
    for (const auto& f : faults) std::cerr << f.to_string() << "\n";
    if (faults.empty()) std::cout << file << ": ok (" << what << ")\n";
    else std::cerr << file << ": " << faults.size() << " fault" << (faults.size() > 1 ? "s" : "") << "\n";
    bad += faults.empty() ? 0 : 1;
  }
  return bad ? 1 : 0;
}

tilth::app::Registration reg{{"validate", "Check data sets and job files; list every fault with file and field",
                              [](CLI::App& sub) {
                                auto files = std::make_shared<std::vector<std::string>>();
                                sub.add_option("files", *files, "Check these data-set or job files (JSON)")->required();
                                return std::function<int()>([files] { return validate_files(*files); });
                              }}};
}  // namespace
