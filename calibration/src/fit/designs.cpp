// Space-filling designs for the global start and for screening.
#include <array>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include "tilth/calibration/fit/optimisers.hpp"

namespace tilth::calibration {

std::vector<std::vector<double>> latin_hypercube(std::size_t n, std::size_t p, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<std::vector<double>> pts(n, std::vector<double>(p));
  std::vector<std::size_t> perm(n);
  for (std::size_t j = 0; j < p; ++j) {
    for (std::size_t i = 0; i < n; ++i) perm[i] = i;
    for (std::size_t i = n; i > 1; --i) {  // Fisher–Yates with our own index mapping
      const auto k = static_cast<std::size_t>(uni(rng) * static_cast<double>(i)) % i;
      std::swap(perm[i - 1], perm[k]);
    }
    for (std::size_t i = 0; i < n; ++i) pts[i][j] = (static_cast<double>(perm[i]) + uni(rng)) / static_cast<double>(n);
  }
  return pts;
}

namespace {
// Joe & Kuo (2008) primitive polynomials and initial direction numbers, dimensions 2..16.
struct SobolDim {
  unsigned s, a;
  std::array<unsigned, 6> m;
};
constexpr SobolDim kSobol[] = {
    {1, 0, {1}},          {2, 1, {1, 3}},           {3, 1, {1, 3, 1}},          {3, 2, {1, 1, 1}},
    {4, 1, {1, 1, 3, 3}}, {4, 4, {1, 3, 5, 13}},    {5, 2, {1, 1, 5, 5, 17}},   {5, 4, {1, 1, 5, 5, 5}},
    {5, 7, {1, 1, 7, 11, 19}}, {5, 11, {1, 1, 5, 1, 1}}, {5, 13, {1, 1, 1, 3, 11}}, {5, 14, {1, 3, 5, 5, 31}},
    {6, 1, {1, 3, 3, 9, 7, 49}}, {6, 13, {1, 1, 1, 15, 21, 21}}, {6, 16, {1, 3, 1, 13, 27, 49}}};
constexpr unsigned kBits = 32;
}  // namespace

std::vector<std::vector<double>> sobol_points(std::size_t n, std::size_t p) {
  if (p > 16) throw std::invalid_argument("sobol_points: at most 16 dimensions");
  std::vector<std::array<std::uint32_t, kBits>> v(p);
  for (unsigned b = 0; b < kBits; ++b) v[0][b] = 1u << (31 - b);
  for (std::size_t j = 1; j < p; ++j) {
    const auto& d = kSobol[j - 1];
    for (unsigned b = 0; b < kBits; ++b) {
      if (b < d.s) {
        v[j][b] = d.m[b] << (31 - b);
      } else {
        std::uint32_t x = v[j][b - d.s] ^ (v[j][b - d.s] >> d.s);
        for (unsigned k = 1; k < d.s; ++k) x ^= ((d.a >> (d.s - 1 - k)) & 1u) * v[j][b - k];
        v[j][b] = x;
      }
    }
  }
  // Gray-code order; the all-zero first point is skipped.
  std::vector<std::vector<double>> pts;
  std::vector<std::uint32_t> x(p, 0);
  for (std::size_t i = 1; i <= n; ++i) {
    unsigned c = 0;
    for (std::size_t k = i - 1; k & 1; k >>= 1) ++c;
    std::vector<double> pt(p);
    for (std::size_t j = 0; j < p; ++j) {
      x[j] ^= v[j][c];
      pt[j] = static_cast<double>(x[j]) / 4294967296.0;
    }
    pts.push_back(pt);
  }
  return pts;
}

}  // namespace tilth::calibration
