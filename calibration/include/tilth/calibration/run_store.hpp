#pragma once
// The run store: every simulation's request, solver version, observables, time series, outcome,
// wall time and timestamp, one small HDF5 file per run. It is the cache (same request → no rerun)
// and the provenance of every reported number.
//
// Layout of a store directory DIR:
//   DIR/runs/<key>.h5            one finished run (key = SimulationRequest::key(threads), 16 hex digits)
//   DIR/runs/.tmp-<key>-*.h5     a run being written (left over only if a writer was killed)
//   DIR/corrupt/<key>.h5         entries found unreadable on open, moved aside (kept for a post-mortem)
// Each run file is written under a temporary name, flushed, fsync'ed, then renamed into place
// (atomic on POSIX) and the directory fsync'ed: a kill at any moment leaves either the complete
// entry or none. The index is the directory listing, rebuilt on open; there is no shared index
// file to corrupt. Each entry carries a checksum over its content, verified on open.
//
// Run file contents (HDF5):
//   /           attributes format=2 (int), key, simulator, solver_version, timestamp (ISO 8601 UTC),
//               checksum (16 hex), seed (uint64), ok (int 0/1), wall_s (double), threads (int: the
//               threads the run had; its chaos depends on them). Format 1 files (written before
//               threads were recorded) are read with threads 0 ("not recorded") and never served:
//               a format-1 entry may have run on more than one thread under the automatic split
//               (a single-point BOBYQA evaluation, say) while its key is a 1-thread request's, so
//               serving it could answer a 1-thread request with another thread count's chaos.
//               Such entries are rerun, once, and stored again in format 2.
//   /request_json   string dataset: SimulationRequest::to_json() (parameters, scenario, fidelity, seed)
//   /error          string dataset (empty when ok)
//   /parameters     group, one double attribute per parameter (for browsing; request_json is authoritative)
//   /observables    group, one double[2] attribute per observable: {value, std_error}
//   /series/<name>  one 1-D double dataset per time series ('/' and '%' in names escaped as %2F, %25)
#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tilth/calibration/simulation.hpp"

namespace tilth::calibration {

struct StoredRun {
  std::string key;
  nlohmann::json request;  // SimulationRequest::to_json()
  SimulationResult result;
  std::string timestamp;   // ISO 8601 UTC, when the run finished
  int threads = 1;         // threads the simulation ran on (part of the key); 0 = not recorded (format 1)
};

class RunStore {
 public:
  // Opens the store at `dir`, creating it if missing. Throws std::runtime_error when it already
  // holds runs and !resume. Removes leftover temporary files; entries that fail to read or fail
  // their checksum are moved to DIR/corrupt/ and listed in corrupt_entries() (they will be rerun).
  RunStore(const std::string& dir, bool resume);

  // A stored, successful run of exactly this request at this thread count (from_cache=true), or
  // nothing. Failed runs are kept for provenance but not served: they are retried.
  std::optional<SimulationResult> find(const SimulationRequest& request, int threads = 1) const;

  // Records a finished run durably (written, fsync'ed and renamed before returning). Thread safe.
  // `timestamp` empty = now.
  void put(const SimulationRequest& request, const SimulationResult& result, const std::string& timestamp = "",
           int threads = 1);

  std::size_t size() const;                    // entries (ok and failed)
  std::vector<StoredRun> runs() const;         // all entries, sorted by key
  const std::vector<std::string>& corrupt_entries() const { return corrupt_; }  // file names
  std::size_t stale_temporaries_removed() const { return stale_removed_; }
  const std::string& directory() const { return dir_; }

  // Reads one run file; throws std::runtime_error naming the file and what is wrong.
  static StoredRun read_run_file(const std::string& path);
  // Writes one run file at `path` (not atomic by itself; put() adds temp+rename+fsync).
  static void write_run_file(const std::string& path, const StoredRun& run);

 private:
  std::string dir_;
  mutable std::mutex mutex_;
  std::map<std::string, StoredRun> runs_;
  std::vector<std::string> corrupt_;
  std::size_t stale_removed_ = 0;
};

std::string iso8601_utc_now();

}  // namespace tilth::calibration
