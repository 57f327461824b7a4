// The AVX2 half of bulk_math.cpp, in a file of its own so that only this file
// is compiled with -mavx2 (see plugin/CMakeLists.txt).
#include <immintrin.h>

#include <cstddef>
#include <limits>

// glibc's AVX2 variant of atan2 (libmvec, GLIBC_2.35), vector ABI name.
extern "C" __m256d _ZGVdN4vv_atan2(__m256d y, __m256d x);

namespace jointkin {

// atan2 of values [0, n - n % 4), 4 at a time; returns how many. The caller
// pads the rest into one more call (calcAtan2, bulk_math.cpp).
std::size_t calcAtan2Avx2(const double* y, const double* x, double* out, std::size_t n) {
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4)
        _mm256_storeu_pd(out + i, _ZGVdN4vv_atan2(_mm256_loadu_pd(y + i), _mm256_loadu_pd(x + i)));
    return i;
}

// scaleMarkerColumns() (bulk_math.h) on frames [0, n - n % 4): the same
// products, and the same NaN (quiet_NaN's bits) where a scaled coordinate is
// NaN. Returns the frames done.
long scaleMarkerColumnsAvx2(const double* x, const double* y, const double* z, long n, double scale,
                            double* px, double* py, double* pz) {
    const __m256d s = _mm256_set1_pd(scale),
                  nan = _mm256_set1_pd(std::numeric_limits<double>::quiet_NaN());
    long f = 0;
    for (; f + 4 <= n; f += 4) {
        const __m256d sx = _mm256_mul_pd(_mm256_loadu_pd(x + f), s),
                      sy = _mm256_mul_pd(_mm256_loadu_pd(y + f), s),
                      sz = _mm256_mul_pd(_mm256_loadu_pd(z + f), s);
        const __m256d missing = _mm256_or_pd(
            _mm256_or_pd(_mm256_cmp_pd(sx, sx, _CMP_UNORD_Q), _mm256_cmp_pd(sy, sy, _CMP_UNORD_Q)),
            _mm256_cmp_pd(sz, sz, _CMP_UNORD_Q));
        _mm256_storeu_pd(px + f, _mm256_blendv_pd(sx, nan, missing));
        _mm256_storeu_pd(py + f, _mm256_blendv_pd(sy, nan, missing));
        _mm256_storeu_pd(pz + f, _mm256_blendv_pd(sz, nan, missing));
    }
    return f;
}

}  // namespace jointkin
