// The SHA-256 that pins the reproduction plans' data files, against the NIST test vectors
// (FIPS 180-2, Appendix B: "abc", the 448-bit and 896-bit messages, a million 'a'; the empty
// string from NIST's example values), for bytes and for files read in chunks.
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "scratch_dir.hpp"
#include "tilth/calibration/reproduce/sha256.hpp"

using tilth::calibration::sha256_file;
using tilth::calibration::sha256_hex;

namespace {
const std::string kMessage448 = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
const std::string kMessage896 =
    "abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu";
const std::string kMillionA(1000000, 'a');
constexpr const char* kAbc = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";
constexpr const char* kEmpty = "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855";
constexpr const char* k448 = "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1";
constexpr const char* k896 = "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1";
constexpr const char* kMillion = "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0";

std::string write_file(const std::string& name, const std::string& bytes) {
  const auto path = tilth::testing_support::scratch_dir("sha256") / name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path.string();
}
}  // namespace

TEST(Sha256, NistVectorsOfBytes) {
  EXPECT_EQ(sha256_hex("abc"), kAbc);
  EXPECT_EQ(sha256_hex(""), kEmpty);
  EXPECT_EQ(sha256_hex(kMessage448), k448);
  EXPECT_EQ(sha256_hex(kMessage896), k896);
  EXPECT_EQ(sha256_hex(kMillionA), kMillion);
  // Bytes, not C strings: an embedded NUL is hashed.
  EXPECT_NE(sha256_hex(std::string("abc\0", 4)), kAbc);
}

TEST(Sha256, FilesGiveTheSameDigestAsTheirBytes) {
  EXPECT_EQ(sha256_file(write_file("abc.txt", "abc")), kAbc);
  EXPECT_EQ(sha256_file(write_file("empty.txt", "")), kEmpty);
  // A million bytes are read in several chunks; the digest must not depend on where they split.
  EXPECT_EQ(sha256_file(write_file("million_a.txt", kMillionA)), kMillion);
}

TEST(Sha256, UnreadableFileNamesThePath) {
  const std::string missing = (tilth::testing_support::scratch_dir("sha256") / "no_such_file.json").string();
  try {
    sha256_file(missing);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
}
