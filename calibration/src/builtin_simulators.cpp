// One line per simulator family. Explicit (not static initialisers), because static libraries
// drop unreferenced registration objects.
#include "tilth/calibration/builtin_simulators.hpp"

#include "tilth/calibration/effects/analytic_surrogate.hpp"
#include "tilth/calibration/models/analytic.hpp"
#include "tilth/calibration/models/dem_static.hpp"
#include "tilth/calibration/models/dem_soil_bin.hpp"

namespace tilth::calibration {

void register_builtin_simulators() {
  register_analytic_simulators();
  register_dem_static_simulators();
  register_dem_soil_bin_simulators();
  register_effect_simulators();  // analytic.draft_effects, so MPI workers know it too
}

}  // namespace tilth::calibration
