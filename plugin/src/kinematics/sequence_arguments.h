// The atan2 arguments of the twelve Euler/Cardan sequences (private to the
// library), shared by the per-rotation path (rotation_sequence.cpp) and the
// column path (frame_columns.cpp) so that both do the same operations. A
// Matrix is anything with operator()(row, column) giving a double: a
// SimTK::Mat33, or one frame of a tile of rotation columns.
// Notation: docs/notation.md.
#pragma once

#include <cmath>

#include "jointkin/rotation_sequence.h"

// Inlined into the column loops so that they vectorise.
#if defined(__GNUC__)
#define JOINTKIN_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define JOINTKIN_ALWAYS_INLINE inline
#endif

namespace jointkin {

// +1 when (i, j, k) is a cyclic permutation of (0, 1, 2), -1 otherwise.
inline double calcParity(int i, int j, int k) {
    return ((i + 1) % 3 == j && (j + 1) % 3 == k) ? 1 : -1;
}

// h > 0 ? a : b, with both already computed: the quotient a is taken even
// where it is not used (x / 0 gives inf or NaN, no trap), so that a loop of
// these compiles to a vector blend rather than a branch.
inline double selectIfPositive(double h, double a, double b) {
    return h > 0 ? a : b;
}

// The three atan2 argument pairs (y_k, x_k) whose angles are q1, q2, q3 of a
// body-fixed sequence a1, a2, a3. Each argument gets +0.0, which turns -0 into
// +0, so an exact zero pair gives angle 0 rather than pi.
struct AngleArguments {
    double y[3], x[3];
};

// Body-fixed R = R_i(q1) R_j(q2) R_k(q3), i != j != k != i.
// q2 = atan2(e r_ik, sqrt(r_ii^2 + r_ij^2)), q1 = atan2(-e r_jk, r_kk),
// q3 = atan2(-e r_ij, r_ii), with e the parity of (i, j, k). For XYZ (e = +1)
// and ZYX (e = -1) these are the source document's formulas. q3 is taken from
// the first rotation removed, R_i(-q1) R = R_j(q2) R_k(q3), which equals the
// direct formula away from gimbal lock and keeps R exactly reproducible near
// it (the idea of Shoemake, Graphics Gems IV, 1994).
template <class Matrix>
JOINTKIN_ALWAYS_INLINE AngleArguments calcCardanArguments(const Matrix& R, int i, int j, int k) {
    const double e = calcParity(i, j, k);
    const double y1 = -e * R(j, k), x1 = R(k, k);
    const double h = std::sqrt(y1 * y1 + x1 * x1);
    const double c1 = selectIfPositive(h, x1 / h, 1.0), s1 = selectIfPositive(h, y1 / h, 0.0);
    // Row j of R_i(-q1) R.
    const double m_ji = c1 * R(j, i) + e * s1 * R(k, i);
    const double m_jj = c1 * R(j, j) + e * s1 * R(k, j);
    const double cos2 = std::sqrt(R(i, i) * R(i, i) + R(i, j) * R(i, j));
    return {{y1 + 0.0, e * R(i, k) + 0.0, e * m_ji + 0.0}, {x1 + 0.0, cos2, m_jj + 0.0}};
}

// Body-fixed R = R_i(q1) R_j(q2) R_i(q3), k the axis not used.
// q2 = atan2(sqrt(r_ij^2 + r_ik^2), r_ii), q1 = atan2(r_ji, -e r_ki), q3 from
// R_i(-q1) R = R_j(q2) R_i(q3) as above.
template <class Matrix>
JOINTKIN_ALWAYS_INLINE AngleArguments calcEulerArguments(const Matrix& R, int i, int j, int k) {
    const double e = calcParity(i, j, k);
    const double y1 = R(j, i), x1 = -e * R(k, i);
    const double h = std::sqrt(y1 * y1 + x1 * x1);
    const double c1 = selectIfPositive(h, x1 / h, 1.0), s1 = selectIfPositive(h, y1 / h, 0.0);
    const double m_jk = c1 * R(j, k) + e * s1 * R(k, k);
    const double m_jj = c1 * R(j, j) + e * s1 * R(k, j);
    const double sin2 = std::sqrt(R(i, j) * R(i, j) + R(i, k) * R(i, k));
    return {{y1 + 0.0, sin2, -e * m_jk + 0.0}, {x1 + 0.0, R(i, i) + 0.0, m_jj + 0.0}};
}

// The axes as a body-fixed sequence: space-fixed a1, a2, a3 with angles q is
// body-fixed a3, a2, a1 with the angles reversed, R = R_a3(q3) R_a2(q2) R_a1(q1).
struct BodyOrder {
    int a1, a2, a3;
    bool reversed;
};

inline BodyOrder makeBodyOrder(const RotationSequence& s) {
    const int a1 = static_cast<int>(s.axes[0]), a2 = static_cast<int>(s.axes[1]),
              a3 = static_cast<int>(s.axes[2]);
    if (s.type == RotationType::BodyFixed) return {a1, a2, a3, false};
    return {a3, a2, a1, true};
}

template <class Matrix>
JOINTKIN_ALWAYS_INLINE AngleArguments calcArguments(const Matrix& R, const BodyOrder& o) {
    if (o.a1 == o.a3) return calcEulerArguments(R, o.a1, o.a2, 3 - o.a1 - o.a2);
    return calcCardanArguments(R, o.a1, o.a2, o.a3);
}

}  // namespace jointkin
