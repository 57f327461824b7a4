// Angles of the twelve Euler/Cardan sequences, body- or space-fixed.
// Notation: docs/notation.md.
#include "jointkin/rotation_sequence.h"

#include <cctype>
#include <cmath>

#include "kinematics/sequence_arguments.h"
#include "support/bulk_math.h"

namespace jointkin {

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

bool isNearGimbalLock(double q2, const RotationSequence& sequence, double margin_rad) {
    return isNearGimbalLock(q2, sequence.isEuler(), margin_rad);
}

}  // namespace jointkin
