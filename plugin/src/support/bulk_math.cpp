#include "support/bulk_math.h"

#include <cpuid.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace jointkin {
// bulk_math_avx2.cpp, compiled with -mavx2; called only where the CPU has AVX2.
// Each does atan2 of [0, n - n % width) and returns how many it did.
std::size_t calcAtan2Avx2(const double* y, const double* x, double* out, std::size_t n);
std::size_t calcAtan2Avx512(const double* y, const double* x, double* out, std::size_t n);
long scaleMarkerColumnsAvx2(const double* x, const double* y, const double* z, long n, double scale,
                            double* px, double* py, double* pz);

namespace {

// JOINTKIN_CPU=baseline or =avx2 caps what the checks below report, so that
// the tests can run the paths of a processor without AVX-512 or without
// AVX2 on one that has them (tests/CMakeLists.txt). Unset or anything else:
// no cap.
int findCpuCap() {
    static const int cap = [] {
        const char* value = std::getenv("JOINTKIN_CPU");
        if (value && std::strcmp(value, "baseline") == 0) return 0;
        if (value && std::strcmp(value, "avx2") == 0) return 1;
        return 2;
    }();
    return cap;
}

}  // namespace

bool hasAvx2() {
    // cpuid leaf 7 EBX bit 5, and the OS saving the AVX state (XCR0 bits 1, 2).
    static const bool avx2 = [] {
        if (findCpuCap() < 1) return false;
        unsigned a = 0, b = 0, c = 0, d = 0;
        if (!__get_cpuid(1, &a, &b, &c, &d) || !(c & (1u << 27)) || !(c & (1u << 28))) return false;
        unsigned lo = 0, hi = 0;
        __asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
        if ((lo & 6u) != 6u) return false;
        return __get_cpuid_count(7, 0, &a, &b, &c, &d) && (b & (1u << 5));
    }();
    return avx2;
}

bool hasAvx512() {
    // cpuid leaf 7 EBX bit 16 (AVX512F), and the OS saving the AVX state and
    // the opmask and zmm registers (XCR0 bits 1, 2, 5, 6 and 7).
    static const bool avx512 = [] {
        if (findCpuCap() < 2) return false;
        unsigned a = 0, b = 0, c = 0, d = 0;
        if (!__get_cpuid(1, &a, &b, &c, &d) || !(c & (1u << 27))) return false;
        unsigned lo = 0, hi = 0;
        __asm__("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
        if ((lo & 0xe6u) != 0xe6u) return false;
        return __get_cpuid_count(7, 0, &a, &b, &c, &d) && (b & (1u << 16));
    }();
    return avx512;
}

void calcAtan2(const double* y, const double* x, double* out, std::size_t n) {
    using Vector = std::size_t (*)(const double*, const double*, double*, std::size_t);
    const Vector vector = hasAvx512() ? calcAtan2Avx512 : hasAvx2() ? calcAtan2Avx2 : nullptr;
    if (!vector) {
        for (std::size_t i = 0; i < n; ++i) out[i] = std::atan2(y[i], x[i]);
        return;
    }
    const std::size_t width = hasAvx512() ? 8 : 4;
    const std::size_t i = vector(y, x, out, n);
    if (i == n) return;
    // The last values go through the same vector call, padded, so a value's
    // result never depends on where it stands in the batch (a trial cut into
    // blocks gives the same bits as one block).
    double yTail[8] = {0, 0, 0, 0, 0, 0, 0, 0}, xTail[8] = {1, 1, 1, 1, 1, 1, 1, 1}, outTail[8];
    std::copy(y + i, y + n, yTail);
    std::copy(x + i, x + n, xTail);
    vector(yTail, xTail, outTail, width);
    std::copy(outTail, outTail + (n - i), out + i);
}

long scaleMarkerColumns(const double* x, const double* y, const double* z, long n, double scale,
                        double* px, double* py, double* pz) {
    return hasAvx2() ? scaleMarkerColumnsAvx2(x, y, z, n, scale, px, py, pz) : 0;
}

}  // namespace jointkin
