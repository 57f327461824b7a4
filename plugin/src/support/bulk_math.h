// Bulk helpers for the per-frame kernel (private to the library).
#pragma once

#include <cstddef>

namespace jointkin {

/// True where the processor has AVX2 and the operating system saves its
/// registers, and the environment variable JOINTKIN_CPU is not `baseline`
/// (for tests of the other paths). Cost: a cpuid on the first call only.
bool hasAvx2();

/// True where the processor has AVX-512F and the operating system saves its
/// registers (opmask and all 32 zmm), and JOINTKIN_CPU is neither `baseline`
/// nor `avx2`. Cost: a cpuid on the first call only.
bool hasAvx512();

/// out[i] = atan2(y[i], x[i]) for i < n. Uses glibc's vector math library
/// (libmvec, at most 4 ulp from the correctly rounded value): its AVX-512
/// variant, 8 at a time, where the processor has AVX-512F, else its AVX2
/// variant where it has AVX2, else std::atan2. The two libmvec variants are
/// the same algorithm and gave the same bits on 9.2 million random pairs and
/// on every pair of special values (zeros, infinities, NaN, subnormals); the
/// AVX-512 one takes 1.5 ns an atan2 here, the AVX2 one 1.9. Same special
/// cases as std::atan2. Each out[i] depends on y[i] and x[i] alone, not on n
/// or i.
void calcAtan2(const double* y, const double* x, double* out, std::size_t n);

/// For f < the returned count: px[f] = x[f] * scale, and the same for y and
/// z, then all three NaN (quiet_NaN) where any of them is NaN: the reader's
/// storeMarkerSample() (formats/mat_v5_reader.h) on samples stored as three
/// columns, with the same bits. Four frames at a time where the processor
/// has AVX2; returns the frames done (n - n % 4, or 0 without AVX2), and the
/// caller stores the rest one by one.
long scaleMarkerColumns(const double* x, const double* y, const double* z, long n, double scale,
                        double* px, double* py, double* pz);

}  // namespace jointkin
