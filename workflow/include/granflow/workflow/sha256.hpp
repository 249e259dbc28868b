#pragma once
#include <cstdint>
#include <string>

namespace granflow::workflow {

/// SHA-256 (FIPS 180-4) of a byte string, as 64 lowercase hex digits.
std::string sha256_hex(const std::string& bytes);

/// Incremental SHA-256 for files too large to hold at once.
class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t size);
  std::string hex();  ///< finishes; the object must not be updated afterwards

 private:
  void block(const unsigned char* p);
  std::uint32_t h_[8];
  unsigned char buf_[64];
  std::size_t fill_ = 0;
  std::uint64_t bits_ = 0;
};

/// SHA-256 of a file's contents; throws InputError naming the path.
std::string sha256_file(const std::string& path);

}  // namespace granflow::workflow
