#pragma once
namespace tilth::calibration {
// Registers every simulator that ships with tilth (analytic models, DEM scenarios). The CLI and
// tests call it once; static libraries would drop self-registering statics, so this is explicit.
// Adding a simulator = one register_*() line in calibration/src/builtin_simulators.cpp.
void register_builtin_simulators();
}  // namespace tilth::calibration
