#pragma once
// What a scenario's balls and grids will take in memory, estimated from the file alone, so a ball
// count or an insertion box too big for the machine is one clear error before anything is
// allocated (rather than an out-of-memory kill half-way through the insertion, or an `int` cell
// index overflowing on an absurd box).
#include <cstdint>
#include <string>
#include <vector>

namespace tilth::solver {

struct Scenario;

// Bytes one ball costs while a run goes on at `threads` OpenMP threads: its state arrays, the
// per-thread force buffers, the neighbour grid, and the Verlet pairs of a dense packing with their
// history (and the copy a rebuild keeps). An estimate, about the measured peak of a settled bin.
double bytes_per_ball(int threads);

// Memory this process may still take: the smaller of /proc/meminfo's MemAvailable (else the
// physical memory, sysconf) and what the cgroup's memory.max leaves, in bytes.
double available_memory_bytes();

// One input's share of the need: the field that sets it, its bytes, and the need in words.
struct MemoryTerm {
  std::string field;
  double bytes = 0.0;
  std::string what;
};

// Throws std::invalid_argument "<source>: <field>: <what>; ... needs about X in all, more than the
// Y of memory available" for the largest term, when the terms add up to more than `available`.
void check_memory_need(const std::string& source, const std::vector<MemoryTerm>& terms, double available);

// The need of `balls` balls at `threads` threads, and of an insertion cell grid over a box of
// extent `ext_*` with cells of the largest diameter `2 r_max`, as terms for check_memory_need.
MemoryTerm balls_term(const std::string& field, double balls, int threads);
MemoryTerm insert_grid_term(const std::string& field, double ext_x, double ext_y, double ext_z, double r_max);

// Throws std::invalid_argument "<source>: <field>: ..." naming the field whose need dominates
// (`insert[k].count`, the ball count, or `insert[k].hi`, the box whose insertion cell grid it
// needs) with the bytes needed and the bytes available, when the scenario's balls at `threads`
// threads and its insertion grids need more than `available` bytes. Allocates nothing.
void check_scenario_memory(const Scenario& sc, int threads, double available);

// "1.5 GiB": bytes for a message.
std::string format_bytes(double bytes);

}  // namespace tilth::solver
