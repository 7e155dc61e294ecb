#pragma once
// One registration function per built-in effect (one source file each in calibration/src/effects/).
// register_builtin_effects() (effect.hpp) calls them all; call that, not these.
namespace tilth::calibration {
void register_damping_line_effect();
void register_rolling_resistance_effect();
void register_capillary_effect();
void register_tool_friction_effect();
}  // namespace tilth::calibration
