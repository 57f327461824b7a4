// XXH3-128 for processors with AVX2, in a file of its own so that only this
// file is compiled with -mavx2 (see plugin/CMakeLists.txt). The hash code is
// the implementation Debian's libxxhash-dev ships in xxhash.h, included here
// whole (XXH_INLINE_ALL: every function static to this file, so nothing clashes
// with libxxhash.so). That library is built for the baseline x86-64 processor
// (SSE2): it hashed a 152 MB trial held in memory in 25 ms, this build in
// 16-20 ms (docs/data-path.md). Same algorithm, so the same hash
// (checksum_test checks it against xxhsum's output).
#define XXH_INLINE_ALL
#include <xxhash.h>

#include <cstring>
#include <new>

#include "support/xxh3_avx2.h"

namespace jointkin {

Xxh3Avx2::Xxh3Avx2() : state_(XXH3_createState()) {
    if (!state_ || XXH3_128bits_reset(static_cast<XXH3_state_t*>(state_)) != XXH_OK) {
        XXH3_freeState(static_cast<XXH3_state_t*>(state_));
        throw std::bad_alloc();
    }
}

Xxh3Avx2::~Xxh3Avx2() {
    XXH3_freeState(static_cast<XXH3_state_t*>(state_));
}

void Xxh3Avx2::update(const void* data, std::size_t size) {
    XXH3_128bits_update(static_cast<XXH3_state_t*>(state_), data, size);
}

void Xxh3Avx2::finish(unsigned char digest[16]) const {
    XXH128_canonical_t canonical;
    XXH128_canonicalFromHash(&canonical,
                             XXH3_128bits_digest(static_cast<const XXH3_state_t*>(state_)));
    std::memcpy(digest, canonical.digest, sizeof canonical.digest);
}

}  // namespace jointkin
