// damping_line: c(v) = max(0, c0 + c1 v) as absolute dashpots (see the header).
#include "tilth/solver/effects/damping_line.hpp"

#include <stdexcept>
#include <string>

#include "tilth/solver/system.hpp"

namespace tilth::solver {

double DampingLine::at(double speed_m_s) const {
  const double c = c0 + c1 * speed_m_s;
  return c > 0.0 ? c : 0.0;
}

void set_absolute_damping(ContactModel& law, double c) {
  if (!(c >= 0.0)) throw std::invalid_argument("damping: c must be >= 0 Ns/m (got " + std::to_string(c) + ")");
  if (c > 0.0) {
    law.damping = DampingMode::Absolute;
    law.cn = law.cs = c;
  } else {
    law.damping = DampingMode::None;
    law.cn = law.cs = 0.0;
  }
}

void apply_damping_line(System& sys, const DampingLine& line, double speed_m_s, const std::vector<std::size_t>& walls) {
  const double c = line.at(speed_m_s);
  set_absolute_damping(sys.contact, c);
  for (std::size_t w : walls) {
    if (w >= sys.walls.size()) throw std::out_of_range("apply_damping_line: no wall " + std::to_string(w));
    set_absolute_damping(sys.walls[w].material, c);
  }
}

}  // namespace tilth::solver
