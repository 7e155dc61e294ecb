#include "tilth/solver/balls.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace tilth::solver {

namespace {
double sphere_mass(double r, double rho) { return rho * 4.0 / 3.0 * kPi * r * r * r; }
}  // namespace

std::size_t Balls::add(const Vec3& position, double radius, double density, const Vec3& velocity) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw std::invalid_argument("ball radius must be > 0 (got " + std::to_string(radius) + ")");
  if (!(density > 0.0) || !std::isfinite(density))
    throw std::invalid_argument("ball density must be > 0 (got " + std::to_string(density) + ")");
  if (!position.allFinite() || !velocity.allFinite())
    throw std::invalid_argument("ball position and velocity must be finite");
  const double mass = sphere_mass(radius, density);
  x.push_back(position);
  v.push_back(velocity);
  w.push_back(Vec3::Zero());
  f.push_back(Vec3::Zero());
  t.push_back(Vec3::Zero());
  r.push_back(radius);
  m.push_back(mass);
  inv_m.push_back(1.0 / mass);
  inv_I.push_back(1.0 / (0.4 * mass * radius * radius));
  id.push_back(next_id++);
  return x.size() - 1;
}

double Balls::density(std::size_t i) const { return m[i] / (4.0 / 3.0 * kPi * r[i] * r[i] * r[i]); }

void Balls::set_radius(std::size_t i, double radius) {
  if (!(radius > 0.0)) throw std::invalid_argument("ball radius must be > 0");
  const double rho = density(i);
  const bool fixed = inv_m[i] == 0.0, locked = inv_I[i] == 0.0;
  r[i] = radius;
  m[i] = sphere_mass(radius, rho);
  inv_m[i] = fixed ? 0.0 : 1.0 / m[i];
  inv_I[i] = locked ? 0.0 : 1.0 / (0.4 * m[i] * radius * radius);
}

namespace {
template <class T>
void apply(std::vector<T>& a, const std::vector<std::uint32_t>& order) {
  std::vector<T> out(a.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
  a.swap(out);
}
}  // namespace

void Balls::permute(const std::vector<std::uint32_t>& order) {
  apply(x, order);
  apply(v, order);
  apply(w, order);
  apply(f, order);
  apply(t, order);
  apply(r, order);
  apply(m, order);
  apply(inv_m, order);
  apply(inv_I, order);
  apply(id, order);
}

}  // namespace tilth::solver
