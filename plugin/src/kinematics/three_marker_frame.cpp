// The three-marker rule (three_marker_frame.h). Notation: docs/notation.md.
#include "jointkin/three_marker_frame.h"

#include <cassert>
#include <cmath>

#include "jointkin/frames.h"

namespace jointkin {
namespace {

// The axis that is neither a nor b.
Axis findThirdAxis(Axis a, Axis b) {
    return static_cast<Axis>(3 - static_cast<int>(a) - static_cast<int>(b));
}

// True when (a, c, b) is an even permutation of (x, y, z).
bool isCyclic(Axis a, Axis c) {
    return (static_cast<int>(a) + 1) % 3 == static_cast<int>(c);
}

// calcThreeMarkerFrameSine builds e1 = unit(A - O), e2 = unit((P - O) x e1),
// e3 = e1 x e2, with P on the +e3 side of the e1-e3 plane. The rule's axes
// are e1 as a, e3 as b and +-e2 as c, the sign keeping the frame right-handed.
SimTK::Transform relabelAxes(const SimTK::Transform& X_GcsE, Axis a, Axis b) {
    const Axis c = findThirdAxis(a, b);
    const SimTK::Mat33& e = X_GcsE.R().asMat33();
    const double sign = isCyclic(a, c) ? 1 : -1;
    SimTK::Mat33 R;
    for (int row = 0; row < 3; ++row) {
        R(row, static_cast<int>(a)) = e(row, 0);
        R(row, static_cast<int>(c)) = sign * e(row, 1);
        R(row, static_cast<int>(b)) = e(row, 2);
    }
    return SimTK::Transform(SimTK::Rotation(R, true), X_GcsE.p());
}

}  // namespace

ThreeMarkerFrameRule::ThreeMarkerFrameRule(std::string origin, std::string axisMarker,
                                           std::string planeMarker, double minAngle_rad, Axis axis,
                                           Axis planeAxis)
    : markers_{std::move(origin), std::move(axisMarker), std::move(planeMarker)},
      minAngle_rad_(minAngle_rad),
      sinMinAngle_(std::sin(minAngle_rad)),
      axis_(axis),
      planeAxis_(planeAxis) {
    assert(axis != planeAxis);
}

void ThreeMarkerFrameRule::calcPoses(const double* const* markers, long n,
                                     SimTK::Transform* X_GcsLcs, unsigned char* flags) const {
    const double* origin = markers[0];
    const double* axis = markers[1];
    const double* plane = markers[2];
    const bool isDocumentRule = axis_ == Axis::X && planeAxis_ == Axis::Z;
    for (long f = 0; f < n; ++f) {
        const long o = 3 * f;
        flags[f] = calcThreeMarkerFrameSine(SimTK::Vec3(origin[o], origin[o + 1], origin[o + 2]),
                                            SimTK::Vec3(axis[o], axis[o + 1], axis[o + 2]),
                                            SimTK::Vec3(plane[o], plane[o + 1], plane[o + 2]),
                                            sinMinAngle_, X_GcsLcs[f]);
        if (!isDocumentRule && flags[f] == FrameOk)
            X_GcsLcs[f] = relabelAxes(X_GcsLcs[f], axis_, planeAxis_);
    }
}

std::vector<std::string> ThreeMarkerFrameRule::describeAxes() const {
    const std::string &o = markers_[0], &axisMarker = markers_[1], &planeMarker = markers_[2];
    const std::string a(1, toChar(axis_)), b(1, toChar(planeAxis_));
    const Axis thirdAxis = findThirdAxis(axis_, planeAxis_);
    const std::string c(1, toChar(thirdAxis));
    const bool cyclic = isCyclic(axis_, thirdAxis);
    return {"origin " + o, a + " = unit(" + axisMarker + " - " + o + ")",
            c + " = unit(" +
                (cyclic ? "(" + planeMarker + " - " + o + ") x " + a
                        : a + " x (" + planeMarker + " - " + o + ")") +
                ")",
            b + " = " + (cyclic ? a + " x " + c : c + " x " + a) + "  (" + planeMarker +
                " on its + side)"};
}

}  // namespace jointkin
