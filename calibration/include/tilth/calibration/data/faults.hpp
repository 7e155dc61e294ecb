#pragma once
// Input faults: every validator collects ALL faults of a file (not just the first) so a user can fix
// a data set or job in one pass. Each fault names the file, the field (a JSON path such as
// "points[3].sigma") and what was expected.
#include <stdexcept>
#include <string>
#include <vector>

namespace tilth::calibration {

struct Fault {
  std::string file;     // path as given by the user
  std::string field;    // JSON path inside the file, e.g. "points[2].covariates.speed"
  std::string message;  // what is wrong and what was expected
  std::string to_string() const;  // "FILE: FIELD: MESSAGE"
};

// Thrown by loaders when a file has faults; what() lists every fault, one per line.
class InputError : public std::invalid_argument {
 public:
  explicit InputError(std::vector<Fault> faults);
  const std::vector<Fault>& faults() const { return faults_; }

 private:
  std::vector<Fault> faults_;
};

// Throws InputError if `faults` is not empty.
void throw_if_faults(const std::vector<Fault>& faults);

}  // namespace tilth::calibration
