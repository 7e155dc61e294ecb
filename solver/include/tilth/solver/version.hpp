#pragma once
namespace tilth::solver {
// Recorded with every simulation in the run store; a change of version invalidates the cache.
const char* version();
}  // namespace tilth::solver
