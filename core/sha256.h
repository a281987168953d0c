#pragma once
// SHA-256 (FIPS 180-4) of byte strings and files, as lowercase hex. Used for the input_sha256 of
// RCS map sidecars (CONVENTIONS.md, Files) and for the CSV checksum a sidecar carries.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace tagforge {

// Incremental hasher: update() any number of times, then digest()/hexDigest() once
// (a finished hasher must be reset() before it is used again).
class Sha256 {
 public:
  Sha256() { reset(); }
  void reset();
  void update(const void* data, size_t size);
  void update(std::string_view s) { update(s.data(), s.size()); }
  std::array<uint8_t, 32> digest();
  std::string hexDigest();

 private:
  void compress(const uint8_t* block);
  std::array<uint32_t, 8> h_{};
  std::array<uint8_t, 64> buf_{};
  size_t bufLen_ = 0;
  uint64_t totalBytes_ = 0;
  bool finished_ = false;
};

// Hex of the SHA-256 of the bytes.
std::string sha256Hex(std::string_view data);
// Hex of the SHA-256 of a file's bytes, read in chunks (any size). A file that cannot be opened
// or read is an InputError naming the file.
std::string sha256FileHex(const std::string& path);
// True for a 64-character lowercase hex string (the form the functions above return).
bool isSha256Hex(std::string_view s);

}  // namespace tagforge
