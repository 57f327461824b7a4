// Angles of the twelve Euler/Cardan sequences, body- or space-fixed.
// Notation: docs/notation.md.
#include "jointkin/rotation_sequence.h"

#include <cctype>
#include <cmath>

#include "support/bulk_math.h"

namespace jointkin {
namespace {

// +1 when (i, j, k) is a cyclic permutation of (0, 1, 2), -1 otherwise.
double calcParity(int i, int j, int k) {
    return ((i + 1) % 3 == j && (j + 1) % 3 == k) ? 1 : -1;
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
AngleArguments calcCardanArguments(const SimTK::Mat33& R, int i, int j, int k) {
    const double e = calcParity(i, j, k);
    const double y1 = -e * R(j, k), x1 = R(k, k);
    const double h = std::sqrt(y1 * y1 + x1 * x1);
    const double c1 = h > 0 ? x1 / h : 1.0, s1 = h > 0 ? y1 / h : 0.0;
    // Row j of R_i(-q1) R.
    const double m_ji = c1 * R(j, i) + e * s1 * R(k, i);
    const double m_jj = c1 * R(j, j) + e * s1 * R(k, j);
    const double cos2 = std::sqrt(R(i, i) * R(i, i) + R(i, j) * R(i, j));
    return {{y1 + 0.0, e * R(i, k) + 0.0, e * m_ji + 0.0}, {x1 + 0.0, cos2, m_jj + 0.0}};
}

// Body-fixed R = R_i(q1) R_j(q2) R_i(q3), k the axis not used.
// q2 = atan2(sqrt(r_ij^2 + r_ik^2), r_ii), q1 = atan2(r_ji, -e r_ki), q3 from
// R_i(-q1) R = R_j(q2) R_i(q3) as above.
AngleArguments calcEulerArguments(const SimTK::Mat33& R, int i, int j, int k) {
    const double e = calcParity(i, j, k);
    const double y1 = R(j, i), x1 = -e * R(k, i);
    const double h = std::sqrt(y1 * y1 + x1 * x1);
    const double c1 = h > 0 ? x1 / h : 1.0, s1 = h > 0 ? y1 / h : 0.0;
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

BodyOrder makeBodyOrder(const RotationSequence& s) {
    const int a1 = static_cast<int>(s.axes[0]), a2 = static_cast<int>(s.axes[1]),
              a3 = static_cast<int>(s.axes[2]);
    if (s.type == RotationType::BodyFixed) return {a1, a2, a3, false};
    return {a3, a2, a1, true};
}

AngleArguments calcArguments(const SimTK::Mat33& R, const BodyOrder& o) {
    if (o.a1 == o.a3) return calcEulerArguments(R, o.a1, o.a2, 3 - o.a1 - o.a2);
    return calcCardanArguments(R, o.a1, o.a2, o.a3);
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
    const BodyOrder order = makeBodyOrder(sequence);
    const AngleArguments a = calcArguments(R_PD, order);
    SimTK::Vec3 q;
    for (int k = 0; k < 3; ++k) q[order.reversed ? 2 - k : k] = std::atan2(a.y[k], a.x[k]);
    return q;
}

void calcSequenceAnglesBatch(const SimTK::Mat33* R_PD, std::size_t n,
                             const RotationSequence& sequence, double* q,
                             std::vector<double>& scratch) {
    const BodyOrder order = makeBodyOrder(sequence);
    scratch.resize(9 * n);
    double* y = scratch.data();  // y[k * n + f]
    double* x = y + 3 * n;
    double* angle = x + 3 * n;
    for (std::size_t f = 0; f < n; ++f) {
        const AngleArguments a = calcArguments(R_PD[f], order);
        for (int k = 0; k < 3; ++k) {
            y[k * n + f] = a.y[k];
            x[k * n + f] = a.x[k];
        }
    }
    calcAtan2(y, x, angle, 3 * n);
    for (std::size_t f = 0; f < n; ++f)
        for (int k = 0; k < 3; ++k) q[3 * f + (order.reversed ? 2 - k : k)] = angle[k * n + f];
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
    if (sequence.isEuler()) return q2 <= margin_rad || q2 >= SimTK::Pi - margin_rad;
    return std::abs(q2) >= SimTK::Pi / 2 - margin_rad;
}

}  // namespace jointkin
