// Angles of the twelve Euler/Cardan sequences, body- or space-fixed.
// Notation: docs/notation.md.
#include "jointkin/rotation_sequence.h"

#include <cctype>
#include <cmath>

namespace jointkin {
namespace {

// +1 when (i, j, k) is a cyclic permutation of (0, 1, 2), -1 otherwise.
double calcParity(int i, int j, int k) {
    return ((i + 1) % 3 == j && (j + 1) % 3 == k) ? 1 : -1;
}

// atan2 that maps -0 arguments to +0, so an exact zero pair gives 0, not pi.
double atan2Clean(double y, double x) {
    return std::atan2(y + 0.0, x + 0.0);
}

// Body-fixed R = R_i(q1) R_j(q2) R_k(q3), i != j != k != i.
// q2 = atan2(e r_ik, sqrt(r_ii^2 + r_ij^2)), q1 = atan2(-e r_jk, r_kk),
// q3 = atan2(-e r_ij, r_ii), with e the parity of (i, j, k). For XYZ (e = +1)
// and ZYX (e = -1) these are the source document's formulas. q3 is computed
// from the first rotation removed, R_i(-q1) R = R_j(q2) R_k(q3), which equals
// the direct formula away from gimbal lock and keeps R exactly reproducible
// near it (Shoemake, Graphics Gems IV, 1994, uses the same idea).
SimTK::Vec3 calcCardanBodyAngles(const SimTK::Mat33& R, int i, int j, int k) {
    const double e = calcParity(i, j, k);
    const double y1 = -e * R(j, k), x1 = R(k, k);
    const double cos2 = std::sqrt(R(i, i) * R(i, i) + R(i, j) * R(i, j));
    const double q2 = std::atan2(e * R(i, k), cos2);
    const double q1 = atan2Clean(y1, x1);
    const double h = std::sqrt(y1 * y1 + x1 * x1);
    const double c1 = h > 0 ? x1 / h : 1.0, s1 = h > 0 ? y1 / h : 0.0;
    // Row j of R_i(-q1) R.
    const double m_ji = c1 * R(j, i) + e * s1 * R(k, i);
    const double m_jj = c1 * R(j, j) + e * s1 * R(k, j);
    const double q3 = atan2Clean(e * m_ji, m_jj);
    return {q1, q2, q3};
}

// Body-fixed R = R_i(q1) R_j(q2) R_i(q3), k the axis not used.
// q2 = atan2(sqrt(r_ij^2 + r_ik^2), r_ii), q1 = atan2(r_ji, -e r_ki), q3 from
// R_i(-q1) R = R_j(q2) R_i(q3) as above.
SimTK::Vec3 calcEulerBodyAngles(const SimTK::Mat33& R, int i, int j, int k) {
    const double e = calcParity(i, j, k);
    const double y1 = R(j, i), x1 = -e * R(k, i);
    const double sin2 = std::sqrt(R(i, j) * R(i, j) + R(i, k) * R(i, k));
    const double q2 = std::atan2(sin2, R(i, i));
    const double q1 = atan2Clean(y1, x1);
    const double h = std::sqrt(y1 * y1 + x1 * x1);
    const double c1 = h > 0 ? x1 / h : 1.0, s1 = h > 0 ? y1 / h : 0.0;
    const double m_jk = c1 * R(j, k) + e * s1 * R(k, k);
    const double m_jj = c1 * R(j, j) + e * s1 * R(k, j);
    const double q3 = atan2Clean(-e * m_jk, m_jj);
    return {q1, q2, q3};
}

SimTK::Vec3 calcBodyAngles(const SimTK::Mat33& R, int a1, int a2, int a3) {
    if (a1 == a3) return calcEulerBodyAngles(R, a1, a2, 3 - a1 - a2);
    return calcCardanBodyAngles(R, a1, a2, a3);
}

SimTK::CoordinateAxis toSimTK(Axis axis) {
    return SimTK::CoordinateAxis(static_cast<int>(axis));
}

}  // namespace

std::optional<Axis> parseAxis(const std::string& text) {
    if (text.size() != 1) return std::nullopt;
    switch (std::tolower(static_cast<unsigned char>(text[0]))) {
        case 'x':
            return Axis::X;
        case 'y':
            return Axis::Y;
        case 'z':
            return Axis::Z;
        default:
            return std::nullopt;
    }
}

char toChar(Axis axis) {
    return "xyz"[static_cast<int>(axis)];
}

std::string RotationSequence::axesName() const {
    std::string name;
    for (Axis a : axes) name += static_cast<char>(std::toupper(toChar(a)));
    return name;
}

const char* RotationSequence::typeName() const {
    return type == RotationType::BodyFixed ? "body-fixed" : "space-fixed";
}

std::optional<RotationSequence> RotationSequence::parse(const std::string& axes,
                                                        const std::string& type) {
    if (axes.size() != 3) return std::nullopt;
    RotationSequence s;
    for (int n = 0; n < 3; ++n) {
        const std::optional<Axis> a = parseAxis(axes.substr(n, 1));
        if (!a) return std::nullopt;
        s.axes[n] = *a;
    }
    if (s.axes[0] == s.axes[1] || s.axes[1] == s.axes[2]) return std::nullopt;
    if (type == "body-fixed")
        s.type = RotationType::BodyFixed;
    else if (type == "space-fixed")
        s.type = RotationType::SpaceFixed;
    else
        return std::nullopt;
    return s;
}

SimTK::Vec3 calcSequenceAngles(const SimTK::Mat33& R_PD, const RotationSequence& sequence) {
    const int a1 = static_cast<int>(sequence.axes[0]);
    const int a2 = static_cast<int>(sequence.axes[1]);
    const int a3 = static_cast<int>(sequence.axes[2]);
    if (sequence.type == RotationType::BodyFixed) return calcBodyAngles(R_PD, a1, a2, a3);
    // Space-fixed a1, a2, a3 with angles q is body-fixed a3, a2, a1 with the
    // angles reversed: R = R_a3(q3) R_a2(q2) R_a1(q1).
    const SimTK::Vec3 q = calcBodyAngles(R_PD, a3, a2, a1);
    return {q[2], q[1], q[0]};
}

SimTK::Rotation calcRotationFromAngles(const SimTK::Vec3& q, const RotationSequence& sequence) {
    SimTK::Rotation R;
    R.setRotationFromThreeAnglesThreeAxes(
        sequence.type == RotationType::BodyFixed ? SimTK::BodyRotationSequence
                                                 : SimTK::SpaceRotationSequence,
        q[0], toSimTK(sequence.axes[0]), q[1], toSimTK(sequence.axes[1]), q[2],
        toSimTK(sequence.axes[2]));
    return R;
}

bool isNearGimbalLock(double q2, const RotationSequence& sequence, double margin_rad) {
    if (sequence.isEuler()) return std::abs(std::sin(q2)) <= std::sin(margin_rad);
    return std::abs(std::cos(q2)) <= std::sin(margin_rad);
}

}  // namespace jointkin
