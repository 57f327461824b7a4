// The AVX-512 part of bulk_math.cpp, in a file of its own so that only this
// file is compiled with -mavx512f (see plugin/CMakeLists.txt); called only
// where hasAvx512().
#include <immintrin.h>

#include <cstddef>

// glibc's AVX-512 variant of atan2 (libmvec, GLIBC_2.35), vector ABI name.
extern "C" __m512d _ZGVeN8vv_atan2(__m512d y, __m512d x);

namespace jointkin {

// atan2 of values [0, n - n % 8), 8 at a time; returns how many. The caller
// pads the rest into one more call (calcAtan2, bulk_math.cpp).
std::size_t calcAtan2Avx512(const double* y, const double* x, double* out, std::size_t n) {
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8)
        _mm512_storeu_pd(out + i, _ZGVeN8vv_atan2(_mm512_loadu_pd(y + i), _mm512_loadu_pd(x + i)));
    return i;
}

}  // namespace jointkin
