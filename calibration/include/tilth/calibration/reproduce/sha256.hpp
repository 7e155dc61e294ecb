#pragma once
// SHA-256 (FIPS 180-4; OpenSSL's libcrypto) of bytes and files. The reproduction plan records the
// checksum of every data file it needs, so a modified or truncated file is caught before any
// simulation runs; the values agree with `sha256sum`, so a user can check them by hand.
#include <string>

namespace tilth::calibration {

std::string sha256_hex(const std::string& bytes);
// Throws std::runtime_error naming the file if it cannot be read.
std::string sha256_file(const std::string& path);

}  // namespace tilth::calibration
