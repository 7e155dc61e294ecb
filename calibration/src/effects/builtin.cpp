// The list of effects that ship with tilth. Adding one: a new file in this folder and one line here.
#include <mutex>

#include "tilth/calibration/effects/builtin.hpp"
#include "tilth/calibration/effects/effect.hpp"

namespace tilth::calibration {

void register_builtin_effects() {
  static std::once_flag once;
  std::call_once(once, [] {
    register_damping_line_effect();
    register_rolling_resistance_effect();
    register_capillary_effect();
    register_tool_friction_effect();
  });
}

}  // namespace tilth::calibration
