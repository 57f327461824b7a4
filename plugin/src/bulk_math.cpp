#include "bulk_math.h"

#include <immintrin.h>
#include <sys/mman.h>

#include <cmath>
#include <cstdint>

// glibc's AVX2 variant of atan2 (libmvec, GLIBC_2.35), vector ABI name.
extern "C" __m256d _ZGVdN4vv_atan2(__m256d y, __m256d x);

namespace jointkin {
namespace {

__attribute__((target("avx2"))) void calcAtan2Avx2(const double* y, const double* x, double* out,
                                                   std::size_t n) {
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4)
        _mm256_storeu_pd(out + i, _ZGVdN4vv_atan2(_mm256_loadu_pd(y + i), _mm256_loadu_pd(x + i)));
    for (; i < n; ++i) out[i] = std::atan2(y[i], x[i]);
}

bool hasAvx2() {
    static const bool avx2 = __builtin_cpu_supports("avx2");
    return avx2;
}

}  // namespace

void calcAtan2(const double* y, const double* x, double* out, std::size_t n) {
    if (hasAvx2()) {
        calcAtan2Avx2(y, x, out, n);
        return;
    }
    for (std::size_t i = 0; i < n; ++i) out[i] = std::atan2(y[i], x[i]);
}

void adviseHugePages(const void* data, std::size_t bytes) {
    constexpr std::uintptr_t kHuge = std::uintptr_t(1) << 21;
    if (bytes < 2 * kHuge) return;
    const auto begin = (reinterpret_cast<std::uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
    const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kHuge - 1);
    if (end > begin)
        ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice only
}

}  // namespace jointkin
