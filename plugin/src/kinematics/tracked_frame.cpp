// The tracked anatomical frame (tracked_frame.h). Notation: docs/notation.md.
#include "jointkin/tracked_frame.h"

#include <cassert>
#include <cmath>

#include "jointkin/frames.h"

namespace jointkin {
namespace {
constexpr double kMinDirection_m = 1e-9;
}  // namespace

TrackedFrameRule::TrackedFrameRule(std::vector<std::string> markers,
                                   std::vector<TrackedPoint> points, int origin,
                                   TrackedAxis primary, TrackedAxis secondary, double minAngle_rad)
    : markers_(std::move(markers)),
      points_(std::move(points)),
      origin_(origin),
      primary_(primary),
      secondary_(secondary),
      minAngle_rad_(minAngle_rad) {
    assert(origin_ >= 0 && origin_ < static_cast<int>(points_.size()));
}

SimTK::Vec3 TrackedFrameRule::calcDirection(const TrackedAxis& axis, const SimTK::Vec3* p) const {
    const SimTK::Vec3 d = p[axis.to] - p[axis.from];
    if (axis.from2 < 0) return d;
    return SimTK::cross(d, p[axis.to2] - p[axis.from2]);
}

void TrackedFrameRule::calcPoses(const double* const* markers, long n, SimTK::Transform* X_GcsLcs,
                                 unsigned char* flags) const {
    std::vector<SimTK::Vec3> p(points_.size());
    for (long f = 0; f < n; ++f) {
        bool finite = true;
        for (size_t k = 0; k < points_.size(); ++k) {
            SimTK::Vec3 sum(0);
            for (const auto& [marker, weight] : points_[k].terms) {
                const double* m = markers[marker] + 3 * f;
                sum += weight * SimTK::Vec3(m[0], m[1], m[2]);
            }
            p[k] = sum;
            finite = finite && sum.isFinite();
        }
        if (!finite) {
            X_GcsLcs[f] = makeNaNTransform();
            flags[f] = FrameMissingMarker;
            continue;
        }
        const SimTK::Vec3 d1 = calcDirection(primary_, p.data());
        const SimTK::Vec3 d2 = calcDirection(secondary_, p.data());
        SimTK::Rotation R_GcsAcs;
        if (!(d1.norm() >= kMinDirection_m && d2.norm() >= kMinDirection_m) ||
            !calcRotationFromTwoAxes(primary_.label, d1, secondary_.label, d2, minAngle_rad_,
                                     R_GcsAcs)) {
            X_GcsLcs[f] = makeNaNTransform();
            flags[f] = FrameDegenerate;
            continue;
        }
        X_GcsLcs[f] = SimTK::Transform(R_GcsAcs, p[origin_]);
        flags[f] = FrameOk;
    }
}

std::string TrackedFrameRule::describeDirection(const TrackedAxis& axis) const {
    std::string text = "(" + points_[axis.to].name + " - " + points_[axis.from].name + ")";
    if (axis.from2 >= 0)
        text += " x (" + points_[axis.to2].name + " - " + points_[axis.from2].name + ")";
    return text;
}

std::vector<std::string> TrackedFrameRule::describeAxes() const {
    const int p = static_cast<int>(primary_.label), s = static_cast<int>(secondary_.label);
    const char third = toChar(static_cast<Axis>(3 - p - s));
    return {"origin " + points_[origin_].name + ", every frame (no calibration)",
            std::string(1, toChar(primary_.label)) + " = unit" + describeDirection(primary_),
            std::string(1, toChar(secondary_.label)) + " = unit" + describeDirection(secondary_) +
                " made perpendicular to " + toChar(primary_.label),
            std::string(1, third) + " completes the right-handed frame"};
}

}  // namespace jointkin
