// The AVX2 half of bulk_math.cpp, in a file of its own so that only this file
// is compiled with -mavx2 (see plugin/CMakeLists.txt).
#include <immintrin.h>

#include <cmath>
#include <cstddef>

// glibc's AVX2 variant of atan2 (libmvec, GLIBC_2.35), vector ABI name.
extern "C" __m256d _ZGVdN4vv_atan2(__m256d y, __m256d x);

namespace jointkin {

void calcAtan2Avx2(const double* y, const double* x, double* out, std::size_t n) {
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4)
        _mm256_storeu_pd(out + i, _ZGVdN4vv_atan2(_mm256_loadu_pd(y + i), _mm256_loadu_pd(x + i)));
    for (; i < n; ++i) out[i] = std::atan2(y[i], x[i]);
}

}  // namespace jointkin
