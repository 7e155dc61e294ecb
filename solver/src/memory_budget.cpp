// The memory estimate behind check_scenario_memory (memory_budget.hpp).
#include "tilth/solver/memory_budget.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "tilth/solver/scenario.hpp"

namespace tilth::solver {

namespace {

// Verlet pairs per ball in a dense packing of the half list with its skin (a settled
// soilbin_liggghts.json bin holds about 4; doubled so a tighter packing or a wider skin fits).
constexpr double kPairsPerBall = 8.0;
// One pair: slots a, b, shear spring, normal force, flags, two adjacency entries; then during a
// rebuild the copy of its history keyed by ids, its bucket and the new pair buffer.
constexpr double kBytesPerPair = (8 + 24 + 8 + 1 + 8) + (8 + 24 + 8 + 1 + 4 + 1 + 8);
// One ball: x, v, w, f, t, r, m, 1/m, 1/I, id; reference positions, id index, adjacency and wall
// CSR starts; the neighbour grid (items, cell ids, at most 8 cells per ball); the insertion's
// radius and its hash-grid entry.
constexpr double kBytesPerBallState = (5 * 24 + 4 * 8 + 4) + (24 + 4 + 4 + 4) + (4 + 4 + 8 * 4) + (8 + 4);
// One thread's force and torque buffers per ball.
constexpr double kBytesPerBallThread = 2 * 24;
// One cell of the insertion's hash grid (a std::vector).
constexpr double kBytesPerInsertCell = 24;

// A "Key: value kB" line of /proc/meminfo, in bytes; negative when absent.
double meminfo_bytes(const std::string& key) {
  std::ifstream f("/proc/meminfo");
  std::string k;
  double kb = 0;
  std::string unit;
  while (f >> k >> kb) {
    std::getline(f, unit);
    if (k == key + ":") return kb * 1024.0;
  }
  return -1.0;
}

// A cgroup v2 file holding one number (or "max"); negative when absent or unlimited.
double cgroup_value(const char* path) {
  std::ifstream f(path);
  std::string s;
  if (!(f >> s) || s == "max") return -1.0;
  try {
    return std::stod(s);
  } catch (const std::exception&) {
    return -1.0;
  }
}

}  // namespace

double bytes_per_ball(int threads) {
  return kBytesPerBallState + kBytesPerBallThread * std::max(threads, 1) + kPairsPerBall * kBytesPerPair;
}

double available_memory_bytes() {
  double avail = meminfo_bytes("MemAvailable");
  if (avail < 0) avail = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
  // In a container the cgroup's limit, not the host's free memory, decides when the kernel kills.
  const double limit = cgroup_value("/sys/fs/cgroup/memory.max");
  if (limit > 0) avail = std::min(avail, std::max(0.0, limit - std::max(0.0, cgroup_value("/sys/fs/cgroup/memory.current"))));
  return avail;
}

std::string format_bytes(double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (bytes >= 1024.0 && u < 6) {
    bytes /= 1024.0;
    ++u;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, u >= 6 && bytes >= 1e4 ? "%.3g %s" : "%.1f %s", bytes, units[u]);
  return buf;
}

MemoryTerm balls_term(const std::string& field, double balls, int threads) {
  const double per_ball = bytes_per_ball(threads);
  char n[32];
  std::snprintf(n, sizeof n, "%.0f", balls);
  return {field, balls * per_ball,
          std::string(n) + " balls need about " + format_bytes(balls * per_ball) + " (" +
              std::to_string(static_cast<long long>(per_ball)) + " bytes per ball at " + std::to_string(threads) +
              " thread" + (threads == 1 ? "" : "s") + ")"};
}

MemoryTerm insert_grid_term(const std::string& field, double ext_x, double ext_y, double ext_z, double r_max) {
  const double h = 2.0 * r_max;
  const double cells = (std::floor(ext_x / h) + 1) * (std::floor(ext_y / h) + 1) * (std::floor(ext_z / h) + 1);
  char c[32];
  std::snprintf(c, sizeof c, "%.3g", cells);
  return {field, cells * kBytesPerInsertCell,
          "the insertion box needs a cell grid of " + std::string(c) + " cells (cell " + std::to_string(h) +
              " m, the largest ball diameter), about " + format_bytes(cells * kBytesPerInsertCell)};
}

void check_memory_need(const std::string& source, const std::vector<MemoryTerm>& terms, double available) {
  double total = 0.0;
  const MemoryTerm* worst = nullptr;
  for (const auto& t : terms) {
    total += t.bytes;
    if (worst == nullptr || t.bytes > worst->bytes) worst = &t;
  }
  if (worst == nullptr || !(total > available)) return;
  throw std::invalid_argument(source + ": " + worst->field + ": " + worst->what + "; the scenario needs about " +
                              format_bytes(total) + " in all, more than the " + format_bytes(available) +
                              " of memory available on this machine");
}

void check_scenario_memory(const Scenario& sc, int threads, double available) {
  std::vector<MemoryTerm> terms;
  double rmax = 0.0;
  for (std::size_t k = 0; k < sc.inserts.size(); ++k) {
    const InsertionRegion& reg = sc.inserts[k];
    const std::string at = "insert[" + std::to_string(k) + "]";
    terms.push_back(balls_term(at + ".count", static_cast<double>(reg.count), threads));
    // The insertion's hash grid: cell = the largest diameter so far (insertion.cpp).
    rmax = std::max(rmax, reg.sizes.largest());
    const Vec3 ext = reg.hi - reg.lo;
    terms.push_back(insert_grid_term(at + ".hi", ext.x(), ext.y(), ext.z(), rmax));
  }
  check_memory_need(sc.source, terms, available);
}

}  // namespace tilth::solver
