// XXH3-128 built for AVX2 (checksum_avx2.cpp), private to the library.
// Includes nothing, so that no inline function of another header is compiled
// with -mavx2 into checksum_avx2.cpp.
#pragma once

#include <cstddef>

namespace jointkin {

/// A streaming XXH3-128 hash, the same as libxxhash's XXH3_128bits_*() to
/// the bit. Construct only where hasAvx2() (support/bulk_math.h).
class Xxh3Avx2 {
  public:
    Xxh3Avx2();
    ~Xxh3Avx2();
    Xxh3Avx2(const Xxh3Avx2&) = delete;
    Xxh3Avx2& operator=(const Xxh3Avx2&) = delete;

    void update(const void* data, std::size_t size);
    /// The hash in its canonical form (16 bytes, big-endian), as xxhsum -H2
    /// prints it.
    void finish(unsigned char digest[16]) const;

  private:
    void* state_;  // an XXH3_state_t of checksum_avx2.cpp's build
};

}  // namespace jointkin
