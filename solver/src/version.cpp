#include "tilth/solver/version.hpp"
namespace tilth::solver {
const char* version() { return TILTH_VERSION; }
}  // namespace tilth::solver
