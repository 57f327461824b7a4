// SHA-256 (FIPS 180-4), for the provenance of input files.
#include <cpuid.h>
#include <immintrin.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "jointkin/error.h"
#include "jointkin/result_file.h"

namespace jointkin {
namespace {

constexpr std::array<uint32_t, 64> kRoundConstants = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};

uint32_t rotr(uint32_t x, int n) {
    return (x >> n) | (x << (32 - n));
}

// FIPS 180-4 section 6.2.2 on `blocks` 64-byte blocks.
void compressPortable(uint32_t* state, const unsigned char* data, size_t blocks) {
    for (; blocks > 0; --blocks, data += 64) {
        uint32_t w[64];
        for (int t = 0; t < 16; ++t)
            w[t] = (uint32_t(data[4 * t]) << 24) | (uint32_t(data[4 * t + 1]) << 16) |
                   (uint32_t(data[4 * t + 2]) << 8) | uint32_t(data[4 * t + 3]);
        for (int t = 16; t < 64; ++t) {
            const uint32_t s0 = rotr(w[t - 15], 7) ^ rotr(w[t - 15], 18) ^ (w[t - 15] >> 3);
            const uint32_t s1 = rotr(w[t - 2], 17) ^ rotr(w[t - 2], 19) ^ (w[t - 2] >> 10);
            w[t] = w[t - 16] + s0 + w[t - 7] + s1;
        }
        uint32_t a = state[0], b = state[1], c = state[2], d = state[3];
        uint32_t e = state[4], f = state[5], g = state[6], h = state[7];
        for (int t = 0; t < 64; ++t) {
            const uint32_t s1 = rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25);
            const uint32_t ch = (e & f) ^ (~e & g);
            const uint32_t t1 = h + s1 + ch + kRoundConstants[t] + w[t];
            const uint32_t s0 = rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22);
            const uint32_t maj = (a & b) ^ (a & c) ^ (b & c);
            const uint32_t t2 = s0 + maj;
            h = g;
            g = f;
            f = e;
            e = d + t1;
            d = c;
            c = b;
            b = a;
            a = t1 + t2;
        }
        state[0] += a;
        state[1] += b;
        state[2] += c;
        state[3] += d;
        state[4] += e;
        state[5] += f;
        state[6] += g;
        state[7] += h;
    }
}

// The same with the x86 SHA extensions (Intel, "New Instructions Supporting
// the Secure Hash Algorithm on Intel Architecture Processors", 2013): the
// state is held as ABEF/CDGH, two rounds per sha256rnds2, and the message
// schedule W[t] for four rounds at once by sha256msg1/sha256msg2.
__attribute__((target("sha,sse4.1,ssse3"))) void compressShaNi(uint32_t* state,
                                                               const unsigned char* data,
                                                               size_t blocks) {
    const __m128i byteSwap = _mm_set_epi64x(0x0c0d0e0f08090a0bULL, 0x0405060700010203ULL);
    const __m128i cdab =
        _mm_shuffle_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(state)), 0xB1);
    const __m128i efgh =
        _mm_shuffle_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(state + 4)), 0x1B);
    __m128i abef = _mm_alignr_epi8(cdab, efgh, 8);
    __m128i cdgh = _mm_blend_epi16(efgh, cdab, 0xF0);
    for (; blocks > 0; --blocks, data += 64) {
        const __m128i abefSaved = abef, cdghSaved = cdgh;
        __m128i w[4];  // rolling window: w[i % 4] holds W[4i .. 4i + 3]
        for (int i = 0; i < 16; ++i) {
            __m128i& wi = w[i % 4];
            if (i < 4) {
                wi = _mm_shuffle_epi8(
                    _mm_loadu_si128(reinterpret_cast<const __m128i*>(data + 16 * i)), byteSwap);
            } else {
                const __m128i w1 = w[(i - 1) % 4], w2 = w[(i - 2) % 4], w3 = w[(i - 3) % 4];
                // wi still holds W[4(i - 4) ..].
                wi = _mm_sha256msg2_epu32(
                    _mm_add_epi32(_mm_sha256msg1_epu32(wi, w3), _mm_alignr_epi8(w1, w2, 4)), w1);
            }
            __m128i message = _mm_add_epi32(
                wi, _mm_loadu_si128(reinterpret_cast<const __m128i*>(&kRoundConstants[4 * i])));
            cdgh = _mm_sha256rnds2_epu32(cdgh, abef, message);
            message = _mm_shuffle_epi32(message, 0x0E);
            abef = _mm_sha256rnds2_epu32(abef, cdgh, message);
        }
        abef = _mm_add_epi32(abef, abefSaved);
        cdgh = _mm_add_epi32(cdgh, cdghSaved);
    }
    const __m128i feba = _mm_shuffle_epi32(abef, 0x1B);
    const __m128i dchg = _mm_shuffle_epi32(cdgh, 0xB1);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(state), _mm_blend_epi16(feba, dchg, 0xF0));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(state + 4), _mm_alignr_epi8(dchg, feba, 8));
}

// SHA extensions when the processor has them, unless JOINTKIN_SHA256_PORTABLE
// is set (the tests use it to check both paths give the same digests).
using CompressFn = void (*)(uint32_t*, const unsigned char*, size_t);
CompressFn chooseCompress() {
    if (std::getenv("JOINTKIN_SHA256_PORTABLE")) return compressPortable;
    // cpuid leaf 7 EBX bit 29: SHA extensions; leaf 1 ECX bit 19: SSE4.1.
    // (cpuid rather than __builtin_cpu_supports("sha"), which clang 14 lacks.)
    unsigned a = 0, b = 0, c = 0, d = 0;
    const bool sse41 = __get_cpuid(1, &a, &b, &c, &d) && (c & (1u << 19));
    const bool sha = __get_cpuid_count(7, 0, &a, &b, &c, &d) && (b & (1u << 29));
    return sha && sse41 ? compressShaNi : compressPortable;
}

class Sha256 {
  public:
    void update(const unsigned char* data, size_t size) {
        length_ += size;
        if (fill_ > 0) {
            const size_t take = std::min(size, size_t(64) - fill_);
            std::memcpy(block_ + fill_, data, take);
            fill_ += take;
            data += take;
            size -= take;
            if (fill_ < 64) return;
            compress_(state_.data(), block_, 1);
            fill_ = 0;
        }
        const size_t blocks = size / 64;
        compress_(state_.data(), data, blocks);
        data += 64 * blocks;
        size -= 64 * blocks;
        std::memcpy(block_, data, size);
        fill_ = size;
    }

    std::string finish() {
        const uint64_t bits = length_ * 8;
        unsigned char tail[128] = {0x80};
        const size_t padding = (fill_ < 56 ? 56 : 120) - fill_;
        for (int i = 0; i < 8; ++i)
            tail[padding + i] = static_cast<unsigned char>(bits >> (56 - 8 * i));
        update(tail, padding + 8);
        std::string hex;
        char buffer[9];
        for (uint32_t h : state_) {
            std::snprintf(buffer, sizeof buffer, "%08x", h);
            hex += buffer;
        }
        return hex;
    }

  private:
    CompressFn compress_ = chooseCompress();
    std::array<uint32_t, 8> state_ = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                      0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
    unsigned char block_[64] = {};
    size_t fill_ = 0;
    uint64_t length_ = 0;
};

}  // namespace

std::string calcSha256(const std::string& bytes) {
    Sha256 hash;
    hash.update(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
    return hash.finish();
}

std::string calcFileSha256(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(ErrorContext{path, 0, "", -1}, "cannot open the file to checksum it");
    Sha256 hash;
    std::vector<char> buffer(1 << 20);
    while (in) {
        in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
        hash.update(reinterpret_cast<const unsigned char*>(buffer.data()),
                    static_cast<size_t>(in.gcount()));
    }
    return hash.finish();
}

}  // namespace jointkin
