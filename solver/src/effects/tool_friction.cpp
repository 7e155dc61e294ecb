// tool_friction as an effect part: the tool wall's Coulomb friction is mu_ratio times its own.
#include "tilth/solver/effects/tool_friction.hpp"

#include <memory>

#include "tilth/solver/effect_parts.hpp"

namespace tilth::solver {

namespace {
class ToolFrictionPart final : public EffectPart {
 public:
  explicit ToolFrictionPart(double ratio) : ratio_(ratio) {}
  void set_tool_material(ContactModel& tool) const override { tool.mu = tool_friction_mu(tool.mu, ratio_); }

 private:
  double ratio_;
};
}  // namespace

void register_tool_friction_part() {
  EffectPartType t;
  t.name = "tool_friction";
  t.description = "ball-tool Coulomb friction mu_ratio x the ball-ball mu";
  // Up to 10: far beyond any soil-tool contact (the calibration explores 0.2-2.5).
  t.parameters = {{"mu_ratio", "-", 0.0, 10.0, 1.0, "ball-tool friction as a multiple of the ball-ball friction mu"}};
  t.acts_in = {"soil_bin"};  // the only scenario with a tool
  t.make = [](const EffectValues& v) { return std::make_unique<ToolFrictionPart>(v.at("mu_ratio")); };
  register_effect_part(std::move(t));
}

}  // namespace tilth::solver
