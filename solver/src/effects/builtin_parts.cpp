// The effect parts that ship with the solver. Adding one: a new file in this folder defining
// `register_NAME_part()`, and one line here (declaration and call).
#include <mutex>

#include "tilth/solver/effect_parts.hpp"

namespace tilth::solver {

void register_damping_line_part();
void register_rolling_resistance_part();
void register_capillary_part();
void register_tool_friction_part();

void register_builtin_effect_parts() {
  static std::once_flag once;
  // Registration order is the order the parts are applied in (their ContactParts' order).
  std::call_once(once, [] {
    register_damping_line_part();
    register_rolling_resistance_part();
    register_capillary_part();
    register_tool_friction_part();
  });
}

}  // namespace tilth::solver
