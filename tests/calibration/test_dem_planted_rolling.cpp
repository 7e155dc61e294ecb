// Issue 6 on the DEM: rolling_resistance planted in reduced-fidelity soil-bin and shear-box data
// (experiments_data/planted/planted_rolling_*.json) must be found, ranked first and, once added,
// explain the misfit (test_dem_planted_support.hpp). Minutes of DEM: label slow.
#include "test_dem_planted_support.hpp"

TEST(DemPlantedEffect, RollingResistanceIsFoundRankedFirstAndExplainsTheMisfit) { planted::run_planted_case("rolling_resistance", "rolling"); }
