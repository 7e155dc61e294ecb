#pragma once
// A content hash that is the same on every run, machine and compiler (std::hash is not): it names
// specimen cache files and run-store entries, so changing it would orphan every cache on disk.
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace tilth::solver {

// FNV-1a, 64 bit.
inline std::uint64_t fnv1a(std::string_view s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// A 64-bit hash as 16 lower-case hex digits.
inline std::string hex16(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace tilth::solver
