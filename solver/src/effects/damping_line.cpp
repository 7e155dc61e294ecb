// damping_line: c(v) = max(0, c0 + c1 v) as absolute dashpots (see the header).
#include "tilth/solver/effects/damping_line.hpp"

#include <memory>
#include <stdexcept>
#include <string>

#include "tilth/solver/effect_parts.hpp"
#include "tilth/solver/system.hpp"

namespace tilth::solver {

double DampingLine::at(double speed_m_s) const {
  const double c = c0 + c1 * speed_m_s;
  return c > 0.0 ? c : 0.0;
}

void apply_damping_line(System& sys, const DampingLine& line, double speed_m_s, const std::vector<std::size_t>& walls) {
  const double c = line.at(speed_m_s);
  set_absolute_damping(sys.contact, c);
  for (std::size_t w : walls) {
    if (w >= sys.walls.size()) throw std::out_of_range("apply_damping_line: no wall " + std::to_string(w));
    set_absolute_damping(sys.walls[w].material, c);
  }
}

namespace {
// The effect part: the dashpot c(v) in every contact, wall contact and bond at the loading speed.
class DampingLinePart final : public EffectPart {
 public:
  explicit DampingLinePart(DampingLine line) : line_(line) {}
  double dashpot(double speed_m_s) const override { return line_.at(speed_m_s); }

 private:
  DampingLine line_;
};
}  // namespace

void register_damping_line_part() {
  EffectPartType t;
  t.name = "damping_line";
  t.description = "viscous damping c(v) = max(0, c0 + c1 v) in contacts, wall contacts and bonds; v = loading speed";
  t.parameters = {{"c0", "Ns/m", 0.0, 1e4, 0.0, "damping coefficient at zero speed"},
                  {"c1", "Ns^2/m", -1e4, 1e4, 0.0, "change of the coefficient per m/s of speed"}};
  // Static tests: v is the shear velocity or the axial platen speed.
  t.acts_in = {"soil_bin", "shear_box", "triaxial"};
  const DampingLine paper = DampingLine::paper();
  t.presets = {{"paper", {{"c0", paper.c0}, {"c1", paper.c1}}}};
  // The paper's soil bin is damped by its line unless a file says "damping_line": "off".
  t.scenario_defaults = {{"soil_bin", "paper"}};
  t.make = [](const EffectValues& v) { return std::make_unique<DampingLinePart>(DampingLine{v.at("c0"), v.at("c1")}); };
  register_effect_part(std::move(t));
}

}  // namespace tilth::solver
