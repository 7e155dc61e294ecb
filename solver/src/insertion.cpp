#include "tilth/solver/insertion.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace tilth::solver {

SizeDistribution SizeDistribution::uniform(double r_min, double r_max) {
  SizeDistribution d;
  d.kind = Kind::Uniform;
  d.r_min = r_min;
  d.r_max = r_max;
  return d;
}

SizeDistribution SizeDistribution::discrete(std::vector<double> radii, std::vector<double> mass_fractions) {
  SizeDistribution d;
  d.kind = Kind::Discrete;
  d.radii = std::move(radii);
  d.mass_fractions = std::move(mass_fractions);
  return d;
}

double SizeDistribution::largest() const {
  if (kind == Kind::Uniform) return r_max;
  return radii.empty() ? 0.0 : *std::max_element(radii.begin(), radii.end());
}

void SizeDistribution::validate(const std::string& where) const {
  if (kind == Kind::Uniform) {
    if (!(r_min > 0.0)) throw std::invalid_argument(where + ".r_min: radius must be > 0");
    if (!(r_max >= r_min)) throw std::invalid_argument(where + ".r_max: must be >= r_min");
  } else {
    if (radii.empty() || radii.size() != mass_fractions.size())
      throw std::invalid_argument(where + ".radii/mass_fractions: need the same, non-zero number of entries");
    double sum = 0.0;
    for (std::size_t k = 0; k < radii.size(); ++k) {
      if (!(radii[k] > 0.0)) throw std::invalid_argument(where + ".radii[" + std::to_string(k) + "]: radius must be > 0");
      if (!(mass_fractions[k] >= 0.0))
        throw std::invalid_argument(where + ".mass_fractions[" + std::to_string(k) + "]: must be >= 0");
      sum += mass_fractions[k];
    }
    if (!(sum > 0.0)) throw std::invalid_argument(where + ".mass_fractions: must not all be zero");
  }
}

std::size_t insert_random(Balls& balls, const InsertionRegion& reg) {
  reg.sizes.validate("insertion.sizes");
  if (!(reg.density > 0.0)) throw std::invalid_argument("insertion.density: must be > 0");
  const double rmax = reg.sizes.largest();
  if (!((reg.hi - reg.lo).minCoeff() > 2.0 * rmax))
    throw std::invalid_argument("insertion.region: box smaller than the largest ball diameter");
  std::mt19937_64 rng(reg.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  // 1. Radii.
  std::vector<double> radii(reg.count);
  if (reg.sizes.kind == SizeDistribution::Kind::Uniform) {
    for (auto& r : radii) r = reg.sizes.r_min + (reg.sizes.r_max - reg.sizes.r_min) * u01(rng);
  } else {
    std::vector<double> w;
    double sum = 0.0;
    for (std::size_t k = 0; k < reg.sizes.radii.size(); ++k) {
      const double rk = reg.sizes.radii[k];
      w.push_back(reg.sizes.mass_fractions[k] / (rk * rk * rk));
      sum += w.back();
    }
    for (auto& r : radii) {
      double u = u01(rng) * sum;
      std::size_t k = 0;
      while (k + 1 < w.size() && u >= w[k]) u -= w[k++];
      r = reg.sizes.radii[k];
    }
  }
  std::stable_sort(radii.begin(), radii.end(), [](double p, double q) { return p > q; });
  // 2. Placement with a hash grid (cell = largest diameter) over the region.
  const double h = 2.0 * std::max(rmax, [&] {
    double m = 0.0;
    for (double r : balls.r) m = std::max(m, r);
    return m;
  }());
  const Vec3 ext = reg.hi - reg.lo;
  const int nx = static_cast<int>(ext.x() / h) + 1, ny = static_cast<int>(ext.y() / h) + 1, nz = static_cast<int>(ext.z() / h) + 1;
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(nx) * ny * nz);
  auto cell_of = [&](const Vec3& p, int& i, int& j, int& k) {
    i = std::clamp(static_cast<int>(std::floor((p.x() - reg.lo.x()) / h)), 0, nx - 1);
    j = std::clamp(static_cast<int>(std::floor((p.y() - reg.lo.y()) / h)), 0, ny - 1);
    k = std::clamp(static_cast<int>(std::floor((p.z() - reg.lo.z()) / h)), 0, nz - 1);
  };
  auto put = [&](std::size_t slot) {
    int i, j, k;
    cell_of(balls.x[slot], i, j, k);
    cells[(static_cast<std::size_t>(k) * ny + j) * nx + i].push_back(static_cast<std::uint32_t>(slot));
  };
  for (std::size_t s = 0; s < balls.size(); ++s) {
    const Vec3& p = balls.x[s];
    if (((p.array() + balls.r[s]) > reg.lo.array()).all() && ((p.array() - balls.r[s]) < reg.hi.array()).all()) put(s);
  }
  auto free_at = [&](const Vec3& p, double r) {
    int ci, cj, ck;
    cell_of(p, ci, cj, ck);
    for (int k = std::max(ck - 1, 0); k <= std::min(ck + 1, nz - 1); ++k)
      for (int j = std::max(cj - 1, 0); j <= std::min(cj + 1, ny - 1); ++j)
        for (int i = std::max(ci - 1, 0); i <= std::min(ci + 1, nx - 1); ++i)
          for (auto s : cells[(static_cast<std::size_t>(k) * ny + j) * nx + i]) {
            const double c = r + balls.r[s];
            if ((balls.x[s] - p).squaredNorm() < c * c) return false;
          }
    return true;
  };
  const std::size_t first = balls.size();
  for (std::size_t b = 0; b < radii.size(); ++b) {
    const double r = radii[b];
    bool placed = false;
    for (int attempt = 0; attempt < reg.max_attempts && !placed; ++attempt) {
      const Vec3 p(reg.lo.x() + r + (ext.x() - 2 * r) * u01(rng), reg.lo.y() + r + (ext.y() - 2 * r) * u01(rng),
                   reg.lo.z() + r + (ext.z() - 2 * r) * u01(rng));
      if (!free_at(p, r)) continue;
      put(balls.add(p, r, reg.density, reg.velocity));
      placed = true;
    }
    if (!placed)
      throw std::runtime_error("insertion: could not place ball " + std::to_string(b + 1) + " of " +
                               std::to_string(reg.count) + " (radius " + std::to_string(r) + " m) after " +
                               std::to_string(reg.max_attempts) + " attempts: the region is too full");
  }
  return first;
}

}  // namespace tilth::solver
