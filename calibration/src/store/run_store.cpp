#include "tilth/calibration/run_store.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <stdexcept>

#include "hdf5_util.hpp"

#include "tilth/solver/stable_hash.hpp"

namespace tilth::calibration {

namespace fs = std::filesystem;

namespace {

constexpr long long kFormat = 2;
constexpr long long kFormatWithoutThreads = 1;

using solver::fnv1a;
using solver::hex16;

// Covers everything a reader reconstructs, so any damaged byte that still parses is caught.
// Format 1 had no thread count; its checksum is kept as it was so those entries still verify.
std::string content_checksum(const StoredRun& run, long long format) {
  std::string text =
      run.key + "\n" + run.request.dump() + "\n" + run.result.to_json().dump() + "\n" + run.timestamp;
  if (format != kFormatWithoutThreads) text += "\nthreads=" + std::to_string(run.threads);
  return hex16(fnv1a(text));
}

void fsync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) throw std::runtime_error("run store: cannot open '" + path + "' to sync: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw std::runtime_error("run store: fsync of '" + path + "' failed: " + std::strerror(errno));
}

bool is_run_file(const fs::path& p) {
  const std::string name = p.filename().string();
  return p.extension() == ".h5" && !name.empty() && name[0] != '.';
}

bool is_temporary(const fs::path& p) { return p.filename().string().rfind(".tmp-", 0) == 0; }

std::atomic<unsigned long> temp_counter{0};

}  // namespace

std::string iso8601_utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void RunStore::write_run_file(const std::string& path, const StoredRun& run) {
  using h5::Handle;
  Handle file(h5::check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                        "run store: cannot create '" + path + "'"),
              H5Fclose);
  const hid_t root = file.get();
  const SimulationResult& r = run.result;
  h5::write_int64_attr(root, "format", kFormat);
  h5::write_string_attr(root, "key", run.key);
  h5::write_string_attr(root, "simulator", run.request.value("simulator", ""));
  h5::write_string_attr(root, "solver_version", r.solver_version);
  h5::write_string_attr(root, "timestamp", run.timestamp);
  h5::write_string_attr(root, "checksum", content_checksum(run, kFormat));
  h5::write_int64_attr(root, "threads", run.threads);
  h5::write_uint64_attr(root, "seed", run.request.value("seed", std::uint64_t{0}));
  h5::write_int64_attr(root, "ok", r.ok ? 1 : 0);
  h5::write_double_attr(root, "wall_s", &r.wall_s, 1);
  h5::write_string_dataset(root, "request_json", run.request.dump());
  h5::write_string_dataset(root, "error", r.error);

  Handle params(h5::check(H5Gcreate2(root, "parameters", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "H5Gcreate2"),
                H5Gclose);
  if (run.request.contains("parameters"))
    for (const auto& [name, v] : run.request.at("parameters").items())
      if (v.is_number()) {
        const double d = v.get<double>();
        h5::write_double_attr(params.get(), name, &d, 1);
      }

  Handle obs(h5::check(H5Gcreate2(root, "observables", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "H5Gcreate2"),
             H5Gclose);
  for (const auto& [name, o] : r.observables) {
    const double pair[2] = {o.value, o.std_error};
    h5::write_double_attr(obs.get(), name, pair, 2);
  }

  Handle series(h5::check(H5Gcreate2(root, "series", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "H5Gcreate2"),
                H5Gclose);
  for (const auto& [name, values] : r.series) h5::write_double_dataset(series.get(), h5::escape_name(name), values);

  if (H5Fflush(root, H5F_SCOPE_GLOBAL) < 0) throw std::runtime_error("run store: cannot flush '" + path + "'");
}

StoredRun RunStore::read_run_file(const std::string& path) {
  using h5::Handle;
  try {
    StoredRun run;
    const h5::QuietErrors quiet;  // a damaged file is expected here: report it ourselves
    Handle file(h5::check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "not a readable HDF5 file"),
                H5Fclose);
    const hid_t root = file.get();
    {
      const long long format = h5::read_int64_attr(root, "format");
      if (format != kFormat && format != kFormatWithoutThreads)
        throw std::runtime_error("unknown format " + std::to_string(format) + " (this build reads 1 and 2)");
      // Format 1 did not record the thread count, and a run's chaos depends on it: such an entry is
      // kept and listed (threads 0, "not recorded") but never served, so it is rerun.
      run.threads = format == kFormatWithoutThreads ? 0 : static_cast<int>(h5::read_int64_attr(root, "threads"));
      if (format != kFormatWithoutThreads && run.threads < 1)
        throw std::runtime_error("threads " + std::to_string(run.threads) + " is not >= 1");
      run.key = h5::read_string_attr(root, "key");
      run.timestamp = h5::read_string_attr(root, "timestamp");
      const std::string checksum = h5::read_string_attr(root, "checksum");
      run.request = nlohmann::json::parse(h5::read_string_dataset(root, "request_json"));
      SimulationResult& r = run.result;
      r.solver_version = h5::read_string_attr(root, "solver_version");
      r.ok = h5::read_int64_attr(root, "ok") != 0;
      const auto wall = h5::read_double_attr(root, "wall_s");
      if (wall.size() != 1) throw std::runtime_error("wall_s is not a scalar");
      r.wall_s = wall[0];
      r.error = h5::read_string_dataset(root, "error");
      {
        Handle obs(h5::check(H5Gopen2(root, "observables", H5P_DEFAULT), "missing group 'observables'"), H5Gclose);
        for (const auto& name : h5::attribute_names(obs.get())) {
          const auto pair = h5::read_double_attr(obs.get(), name);
          if (pair.size() != 2) throw std::runtime_error("observable '" + name + "' is not {value, std_error}");
          r.observables[name] = {pair[0], pair[1]};
        }
      }
      {
        Handle series(h5::check(H5Gopen2(root, "series", H5P_DEFAULT), "missing group 'series'"), H5Gclose);
        for (const auto& name : h5::link_names(series.get()))
          r.series[h5::unescape_name(name)] = h5::read_double_dataset(series.get(), name);
      }
      if (content_checksum(run, format) != checksum) throw std::runtime_error("checksum mismatch (content damaged)");
      const std::string stem = fs::path(path).stem().string();
      if (stem != run.key) throw std::runtime_error("file name does not match its key '" + run.key + "'");
    }
    return run;
  } catch (const std::exception& e) {
    throw std::runtime_error("run store entry '" + path + "': " + e.what());
  }
}

RunStore::RunStore(const std::string& dir, bool resume) : dir_(dir) {
  const fs::path runs_dir = fs::path(dir) / "runs";
  std::error_code ec;
  fs::create_directories(runs_dir, ec);
  if (ec) throw std::runtime_error("run store: cannot create directory '" + runs_dir.string() + "': " + ec.message());

  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(runs_dir)) {
    if (!entry.is_regular_file()) continue;
    if (is_temporary(entry.path())) {
      // A writer was killed before its rename: the run never finished, so it is simply redone.
      fs::remove(entry.path(), ec);
      ++stale_removed_;
    } else if (is_run_file(entry.path())) {
      files.push_back(entry.path());
    }
  }
  if (!files.empty() && !resume)
    throw std::runtime_error("run store '" + dir + "' already holds " + std::to_string(files.size()) +
                             " runs: pass --resume to reuse them, or choose another output directory");

  for (const auto& path : files) {
    try {
      StoredRun run = read_run_file(path.string());
      runs_.emplace(run.key, std::move(run));
    } catch (const std::exception&) {
      // Keep the damaged file for a post-mortem but out of the index; the run will be redone.
      const fs::path aside_dir = fs::path(dir) / "corrupt";
      fs::create_directories(aside_dir, ec);
      fs::rename(path, aside_dir / path.filename(), ec);
      if (ec) fs::remove(path, ec);
      corrupt_.push_back(path.filename().string());
    }
  }
}

std::optional<SimulationResult> RunStore::find(const SimulationRequest& request, int threads) const {
  const std::string key = request.key(threads);
  std::lock_guard lock(mutex_);
  auto it = runs_.find(key);
  if (it == runs_.end() || !it->second.result.ok) return std::nullopt;
  // The key is a 64-bit hash: compare the full request so a collision can never serve wrong data.
  if (it->second.request != request.to_json() || it->second.threads != threads) return std::nullopt;
  SimulationResult r = it->second.result;
  r.from_cache = true;
  return r;
}

void RunStore::put(const SimulationRequest& request, const SimulationResult& result, const std::string& timestamp,
                   int threads) {
  StoredRun run;
  run.key = request.key(threads);
  run.threads = threads;
  run.request = request.to_json();
  run.result = result;
  run.result.from_cache = false;
  run.timestamp = timestamp.empty() ? iso8601_utc_now() : timestamp;

  const fs::path runs_dir = fs::path(dir_) / "runs";
  const fs::path final_path = runs_dir / (run.key + ".h5");
  const fs::path temp_path = runs_dir / (".tmp-" + run.key + "-" + std::to_string(::getpid()) + "-" +
                                         std::to_string(temp_counter.fetch_add(1)) + ".h5");
  try {
    write_run_file(temp_path.string(), run);
    fsync_path(temp_path.string(), false);
  } catch (...) {
    std::error_code ec;
    fs::remove(temp_path, ec);
    throw;
  }
  std::lock_guard lock(mutex_);
  if (std::rename(temp_path.c_str(), final_path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::error_code ec;
    fs::remove(temp_path, ec);
    throw std::runtime_error("run store: cannot rename into '" + final_path.string() + "': " + why);
  }
  fsync_path(runs_dir.string(), true);
  runs_[run.key] = std::move(run);
}

std::size_t RunStore::size() const {
  std::lock_guard lock(mutex_);
  return runs_.size();
}

std::vector<StoredRun> RunStore::runs() const {
  std::lock_guard lock(mutex_);
  std::vector<StoredRun> out;
  out.reserve(runs_.size());
  for (const auto& [k, r] : runs_) out.push_back(r);
  return out;
}

}  // namespace tilth::calibration
