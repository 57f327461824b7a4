// Euler/Cardan rotation sequences and their angles. Radians throughout.
// Frame notation: docs/notation.md.
#pragma once

#include <SimTKcommon.h>

#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace jointkin {

enum class Axis : int { X = 0, Y = 1, Z = 2 };
enum class RotationType { BodyFixed, SpaceFixed };

/// "x", "y", "z" (any case) -> Axis.
std::optional<Axis> parseAxis(const std::string& text);
char toChar(Axis axis);  ///< 'x', 'y', 'z'

/// A named sequence of three elementary rotations, e.g. body-fixed XYZ.
/// Body-fixed:  R = R_a1(q1) * R_a2(q2) * R_a3(q3) (each about the moved axes).
/// Space-fixed: R = R_a3(q3) * R_a2(q2) * R_a1(q1) (each about the fixed axes).
/// Cardan sequences use three different axes (XYZ, ZYX, ...); Euler sequences
/// repeat the first axis (ZXZ, XYX, ...). Twelve of each kind of type.
struct RotationSequence {
    std::array<Axis, 3> axes{Axis::X, Axis::Y, Axis::Z};
    RotationType type = RotationType::BodyFixed;

    bool isEuler() const { return axes[0] == axes[2]; }
    /// "XYZ" etc.
    std::string axesName() const;
    /// "body-fixed" or "space-fixed".
    const char* typeName() const;
    /// Parses "XYZ"/"zyx" and "body-fixed"/"space-fixed". nullopt if the axes do
    /// not form one of the twelve sequences (no axis twice in a row).
    static std::optional<RotationSequence> parse(const std::string& axes, const std::string& type);
};

/// The three angles q of `R_PD` in `sequence`, radians. For the two sequences
/// of the source document these are exactly its formulas, e.g. body-fixed
/// Z-Y-X: q = (psi, theta, phi) with psi = atan2(r21, r11),
/// theta = atan2(-r31, sqrt(r11^2 + r21^2)), phi = atan2(r32, r33).
/// Ranges: q1, q3 in (-pi, pi]; Cardan q2 in [-pi/2, pi/2], Euler q2 in [0, pi].
/// At gimbal lock (Cardan |q2| = pi/2, Euler q2 = 0 or pi) q1 and q3 are not
/// separable; the result still reproduces R, see isNearGimbalLock().
SimTK::Vec3 calcSequenceAngles(const SimTK::Mat33& R_PD, const RotationSequence& sequence);

/// calcSequenceAngles() for n rotations: q[3 * i + k] is angle k of R_PD[i].
/// The atan2 arguments are the same; the atan2 itself may be glibc's vector
/// version (within 4 ulp). `scratch` is reused working memory.
void calcSequenceAnglesBatch(const SimTK::Mat33* R_PD, std::size_t n,
                             const RotationSequence& sequence, double* q,
                             std::vector<double>& scratch);

/// The rotation that `sequence` and angles `q` (radians) describe.
SimTK::Rotation calcRotationFromAngles(const SimTK::Vec3& q, const RotationSequence& sequence);

/// True when the middle angle q2 (in its principal range) is within
/// `margin_rad` of the singular value: +-pi/2 for Cardan, 0 or pi for Euler.
bool isNearGimbalLock(double q2, const RotationSequence& sequence, double margin_rad);
/// The same for a sequence that `isEuler` or not: inline, for loops over
/// frames.
inline bool isNearGimbalLock(double q2, bool isEuler, double margin_rad) {
    if (isEuler) return q2 <= margin_rad || q2 >= static_cast<double>(SimTK_PI) - margin_rad;
    return std::abs(q2) >= static_cast<double>(SimTK_PI) / 2 - margin_rad;
}

}  // namespace jointkin
