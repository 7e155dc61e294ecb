#include "tilth/calibration/data/faults.hpp"

namespace tilth::calibration {

std::string Fault::to_string() const {
  std::string s = file;
  if (!field.empty()) s += ": " + field;
  return s + ": " + message;
}

namespace {
std::string join_faults(const std::vector<Fault>& faults) {
  std::string s;
  for (std::size_t i = 0; i < faults.size(); ++i) {
    if (i) s += "\n";
    s += faults[i].to_string();
  }
  return s;
}
}  // namespace

InputError::InputError(std::vector<Fault> faults)
    : std::invalid_argument(join_faults(faults)), faults_(std::move(faults)) {}

void throw_if_faults(const std::vector<Fault>& faults) {
  if (!faults.empty()) throw InputError(faults);
}

}  // namespace tilth::calibration
