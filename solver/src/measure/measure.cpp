// Measurement spheres: porosity by exact partial volumes, coordination number, sliding fraction.
#include "tilth/solver/measure.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tilth/solver/bond.hpp"
#include "tilth/solver/system.hpp"

namespace tilth::solver {

double sphere_intersection_volume(double R, double r, double d) {
  if (d >= R + r) return 0.0;
  if (d <= std::abs(R - r)) {
    const double m = std::min(R, r);
    return 4.0 / 3.0 * kPi * m * m * m;  // one lies inside the other
  }
  // Two-sphere lens: V = π (R + r − d)² (d² + 2dr − 3r² + 2dR + 6rR − 3R²) / (12 d).
  const double s = R + r - d;
  return kPi * s * s * (d * d + 2.0 * d * r - 3.0 * r * r + 2.0 * d * R + 6.0 * r * R - 3.0 * R * R) / (12.0 * d);
}

MeasureResult measure(const System& system, const MeasureSphere& sphere) {
  if (!(sphere.radius > 0.0)) throw std::invalid_argument("measure sphere: radius must be > 0");
  const Balls& B = system.balls;
  const PairList& P = system.pairs();
  const BondPart* bonds = find_bond_part(system);
  const double R = sphere.radius, R2 = R * R;
  MeasureResult out;
  for (std::size_t i = 0; i < B.size(); ++i) {
    const double d = (B.x[i] - sphere.centre).norm();
    out.solid_volume += sphere_intersection_volume(R, B.r[i], d);
    out.balls_inside += d * d < R2;
  }
  std::size_t ends_inside = 0;  // contact ends on balls whose centre is inside
  const double mu = system.contact.mu;
  for (std::size_t p = 0; p < P.size(); ++p) {
    const bool touching = (P.flags[p] & pair_flag::kTouching) != 0;
    const bool bonded = bonds != nullptr && bonds->is_bonded(system, p);
    if (!touching && !bonded) continue;
    const std::uint32_t a = P.a[p], b = P.b[p];
    ends_inside += ((B.x[a] - sphere.centre).squaredNorm() < R2) + ((B.x[b] - sphere.centre).squaredNorm() < R2);
    const Vec3 d = B.x[b] - B.x[a];
    const double dist = d.norm();
    const double gap = dist - B.r[a] - B.r[b];
    const Vec3 point = B.x[a] + (B.r[a] + 0.5 * gap) / dist * d;
    if ((point - sphere.centre).squaredNorm() >= R2) continue;
    ++out.contacts_inside;
    const double fn = P.fn[p];
    if (!bonded && touching && fn > 0.0 && P.fs[p].norm() >= 0.999 * mu * fn) ++out.sliding_contacts;
  }
  out.porosity = 1.0 - out.solid_volume / (4.0 / 3.0 * kPi * R * R * R);
  out.coordination_number = out.balls_inside ? static_cast<double>(ends_inside) / static_cast<double>(out.balls_inside) : 0.0;
  out.sliding_fraction =
      out.contacts_inside ? static_cast<double>(out.sliding_contacts) / static_cast<double>(out.contacts_inside) : 0.0;
  return out;
}

}  // namespace tilth::solver
