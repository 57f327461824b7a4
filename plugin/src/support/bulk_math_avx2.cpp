// The AVX2 half of bulk_math.cpp, in a file of its own so that only this file
// is compiled with -mavx2 (see plugin/CMakeLists.txt).
#include <immintrin.h>

#include <cstddef>

// glibc's AVX2 variant of atan2 (libmvec, GLIBC_2.35), vector ABI name.
extern "C" __m256d _ZGVdN4vv_atan2(__m256d y, __m256d x);

namespace jointkin {

void calcAtan2Avx2(const double* y, const double* x, double* out, std::size_t n) {
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4)
        _mm256_storeu_pd(out + i, _ZGVdN4vv_atan2(_mm256_loadu_pd(y + i), _mm256_loadu_pd(x + i)));
    if (i == n) return;
    // The last one to three values go through the same vector call, padded,
    // so a value's result never depends on where it stands in the batch (a
    // trial cut into blocks gives the same bits as one block).
    double yTail[4] = {0, 0, 0, 0}, xTail[4] = {1, 1, 1, 1}, outTail[4];
    for (std::size_t k = 0; i + k < n; ++k) {
        yTail[k] = y[i + k];
        xTail[k] = x[i + k];
    }
    _mm256_storeu_pd(outTail, _ZGVdN4vv_atan2(_mm256_loadu_pd(yTail), _mm256_loadu_pd(xTail)));
    for (std::size_t k = 0; i + k < n; ++k) out[i + k] = outTail[k];
}

}  // namespace jointkin
