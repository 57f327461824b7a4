// The AVX2 half of frame_columns.cpp, in a file of its own so that only this
// file is compiled with -mavx2 (see plugin/CMakeLists.txt); called only where
// the processor has AVX2. -mavx2 does not enable FMA, so every product is
// rounded before it is added, as in the scalar code.
#include <immintrin.h>

#include "kinematics/frame_columns_avx2.h"

namespace jointkin {

namespace {

// Marker k's x, y and z of frames f to f + 3, from its columns.
struct ColumnLoader {
    const TriadPointers& c;
    void operator()(int k, long f, __m256d& x, __m256d& y, __m256d& z) const {
        const double* const* m = k == 0 ? c.o : k == 1 ? c.a : c.p;
        x = _mm256_loadu_pd(m[0] + f);
        y = _mm256_loadu_pd(m[1] + f);
        z = _mm256_loadu_pd(m[2] + f);
    }
};

// The same from its rows (x, y, z of one frame side by side): three loads of
// x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3, regrouped by lanes and blends.
struct RowLoader {
    const TriadPointers& c;
    void operator()(int k, long f, __m256d& x, __m256d& y, __m256d& z) const {
        const double* p = c.rows[k] + 3 * f;
        const __m256d r0 = _mm256_loadu_pd(p), r1 = _mm256_loadu_pd(p + 4),
                      r2 = _mm256_loadu_pd(p + 8);
        const __m256d m1 = _mm256_permute2f128_pd(r0, r1, 0x30);  // x0 y0 x2 y2
        const __m256d m2 = _mm256_permute2f128_pd(r0, r2, 0x21);  // z0 x1 z2 x3
        const __m256d m3 = _mm256_permute2f128_pd(r1, r2, 0x30);  // y1 z1 y3 z3
        x = _mm256_blend_pd(m1, m2, 0b1010);
        y = _mm256_shuffle_pd(m1, m3, 0b0101);
        z = _mm256_blend_pd(m2, m3, 0b1010);
    }
};

// calcThreeMarkerFrameSine() (frames.cpp) on four frames at a time, the
// same operations in the same order.
template <class Loader>
long buildFrames(const TriadPointers& c, Loader load, double minEdge_m, double sinMinAngle,
                 long n) {
    const __m256d one = _mm256_set1_pd(1.0), minEdge = _mm256_set1_pd(minEdge_m),
                  minEdge2 = _mm256_set1_pd(minEdge_m * minEdge_m),
                  sinMin2 = _mm256_set1_pd(sinMinAngle * sinMinAngle);
    auto mul = [](__m256d a, __m256d b) { return _mm256_mul_pd(a, b); };
    auto sub = [](__m256d a, __m256d b) { return _mm256_sub_pd(a, b); };
    auto add = [](__m256d a, __m256d b) { return _mm256_add_pd(a, b); };
    auto dot = [&](__m256d a, __m256d b, __m256d d) {
        return add(add(mul(a, a), mul(b, b)), mul(d, d));
    };
    long f = 0;
    for (; f + 4 <= n; f += 4) {
        __m256d o0, o1, o2, a0, a1, a2, p0, p1, p2;
        load(0, f, o0, o1, o2);
        load(1, f, a0, a1, a2);
        load(2, f, p0, p1, p2);
        const __m256d u0 = sub(a0, o0), u1 = sub(a1, o1), u2 = sub(a2, o2);
        const __m256d w0 = sub(p0, o0), w1 = sub(p1, o1), w2 = sub(p2, o2);
        const __m256d lu = _mm256_sqrt_pd(dot(u0, u1, u2)), lw2 = dot(w0, w1, w2);
        const __m256d iu = _mm256_div_pd(one, lu);
        const __m256d x0 = mul(u0, iu), x1 = mul(u1, iu), x2 = mul(u2, iu);
        const __m256d c0 = sub(mul(w1, x2), mul(w2, x1)), c1 = sub(mul(w2, x0), mul(w0, x2)),
                      c2 = sub(mul(w0, x1), mul(w1, x0));
        const __m256d lc2 = dot(c0, c1, c2);
        const __m256d ic = _mm256_div_pd(one, _mm256_sqrt_pd(lc2));
        const __m256d y0 = mul(c0, ic), y1 = mul(c1, ic), y2 = mul(c2, ic);
        _mm256_storeu_pd(c.R[0][0] + f, x0);
        _mm256_storeu_pd(c.R[0][1] + f, y0);
        _mm256_storeu_pd(c.R[0][2] + f, sub(mul(x1, y2), mul(x2, y1)));
        _mm256_storeu_pd(c.R[1][0] + f, x1);
        _mm256_storeu_pd(c.R[1][1] + f, y1);
        _mm256_storeu_pd(c.R[1][2] + f, sub(mul(x2, y0), mul(x0, y2)));
        _mm256_storeu_pd(c.R[2][0] + f, x2);
        _mm256_storeu_pd(c.R[2][1] + f, y2);
        _mm256_storeu_pd(c.R[2][2] + f, sub(mul(x0, y1), mul(x1, y0)));
        _mm256_storeu_pd(c.t[0] + f, o0);
        _mm256_storeu_pd(c.t[1] + f, o1);
        _mm256_storeu_pd(c.t[2] + f, o2);
        // Ordered comparisons: false where either side is NaN, as in C++.
        const __m256d ok = _mm256_and_pd(_mm256_and_pd(_mm256_cmp_pd(lu, minEdge, _CMP_GE_OQ),
                                                       _mm256_cmp_pd(lw2, minEdge2, _CMP_GE_OQ)),
                                         _mm256_cmp_pd(lc2, mul(lw2, sinMin2), _CMP_GE_OQ));
        _mm256_storeu_pd(c.built + f, _mm256_and_pd(ok, one));
    }
    return f;
}

}  // namespace

long buildThreeMarkerFramesAvx2(const TriadPointers& c, double minEdge_m, double sinMinAngle,
                                long n) {
    return c.rows[0] ? buildFrames(c, RowLoader{c}, minEdge_m, sinMinAngle, n)
                     : buildFrames(c, ColumnLoader{c}, minEdge_m, sinMinAngle, n);
}

long calcSequenceArgumentsAvx2(const double* const* R, int i, int j, int k, bool euler, long n,
                               long stride, double* y, double* x) {
    const double e = ((i + 1) % 3 == j && (j + 1) % 3 == k) ? 1 : -1;  // calcParity()
    const __m256d E = _mm256_set1_pd(e), minusE = _mm256_set1_pd(-e), zero = _mm256_set1_pd(0.0),
                  one = _mm256_set1_pd(1.0);
    auto at = [&](int r, int c, long f) { return _mm256_loadu_pd(R[3 * r + c] + f); };
    auto mul = [](__m256d a, __m256d b) { return _mm256_mul_pd(a, b); };
    auto add = [](__m256d a, __m256d b) { return _mm256_add_pd(a, b); };
    auto store = [&](int m, long f, __m256d ym, __m256d xm) {
        _mm256_storeu_pd(y + m * stride + f, ym);
        _mm256_storeu_pd(x + m * stride + f, xm);
    };
    long f = 0;
    for (; f + 4 <= n; f += 4) {
        // Cardan: y1 = -e r_jk, x1 = r_kk; Euler: y1 = r_ji, x1 = -e r_ki.
        const __m256d y1 = euler ? at(j, i, f) : mul(minusE, at(j, k, f));
        const __m256d x1 = euler ? mul(minusE, at(k, i, f)) : at(k, k, f);
        const __m256d h = _mm256_sqrt_pd(add(mul(y1, y1), mul(x1, x1)));
        const __m256d positive = _mm256_cmp_pd(h, zero, _CMP_GT_OQ);
        const __m256d c1 = _mm256_blendv_pd(one, _mm256_div_pd(x1, h), positive);
        const __m256d s1 = _mm256_blendv_pd(zero, _mm256_div_pd(y1, h), positive);
        const __m256d es1 = mul(E, s1);
        const int a = euler ? k : i;  // m_ja: m_ji (Cardan) or m_jk (Euler)
        const __m256d m_ja = add(mul(c1, at(j, a, f)), mul(es1, at(k, a, f)));
        const __m256d m_jj = add(mul(c1, at(j, j, f)), mul(es1, at(k, j, f)));
        store(0, f, add(y1, zero), add(x1, zero));
        if (euler) {
            const __m256d rij = at(i, j, f), rik = at(i, k, f);
            store(1, f, _mm256_sqrt_pd(add(mul(rij, rij), mul(rik, rik))), add(at(i, i, f), zero));
            store(2, f, add(mul(minusE, m_ja), zero), add(m_jj, zero));
        } else {
            const __m256d rii = at(i, i, f), rij = at(i, j, f);
            store(1, f, add(mul(E, at(i, k, f)), zero),
                  _mm256_sqrt_pd(add(mul(rii, rii), mul(rij, rij))));
            store(2, f, add(mul(E, m_ja), zero), add(m_jj, zero));
        }
    }
    return f;
}

}  // namespace jointkin
