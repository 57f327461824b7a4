// The AVX-512 part of bulk_math.cpp, in a file of its own so that only this
// file is compiled with -mavx512f (see plugin/CMakeLists.txt); called only
// where hasAvx512().
#include <immintrin.h>

#include <cstddef>

// glibc's AVX-512 variant of atan2 (libmvec, GLIBC_2.35), vector ABI name.
extern "C" __m512d _ZGVeN8vv_atan2(__m512d y, __m512d x);

namespace jointkin {

void calcAtan2Avx512(const double* y, const double* x, double* out, std::size_t n) {
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8)
        _mm512_storeu_pd(out + i, _ZGVeN8vv_atan2(_mm512_loadu_pd(y + i), _mm512_loadu_pd(x + i)));
    if (i == n) return;
    // The last one to seven values go through the same vector call, padded,
    // so a value's result never depends on where it stands in the batch.
    double yTail[8] = {0, 0, 0, 0, 0, 0, 0, 0}, xTail[8] = {1, 1, 1, 1, 1, 1, 1, 1}, outTail[8];
    for (std::size_t k = 0; i + k < n; ++k) {
        yTail[k] = y[i + k];
        xTail[k] = x[i + k];
    }
    _mm512_storeu_pd(outTail, _ZGVeN8vv_atan2(_mm512_loadu_pd(yTail), _mm512_loadu_pd(xTail)));
    for (std::size_t k = 0; i + k < n; ++k) out[i + k] = outTail[k];
}

}  // namespace jointkin
