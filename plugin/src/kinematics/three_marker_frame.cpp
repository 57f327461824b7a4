// The source document's three-marker rule (three_marker_frame.h).
#include "jointkin/three_marker_frame.h"

#include <cmath>

#include "jointkin/frames.h"

namespace jointkin {

ThreeMarkerFrameRule::ThreeMarkerFrameRule(std::string origin, std::string axis, std::string plane,
                                           double minAngle_rad)
    : markers_{std::move(origin), std::move(axis), std::move(plane)},
      minAngle_rad_(minAngle_rad),
      sinMinAngle_(std::sin(minAngle_rad)) {}

void ThreeMarkerFrameRule::calcPoses(const double* const* markers, long n,
                                     SimTK::Transform* X_GcsLcs, unsigned char* flags) const {
    const double* origin = markers[0];
    const double* axis = markers[1];
    const double* plane = markers[2];
    for (long f = 0; f < n; ++f) {
        const long o = 3 * f;
        flags[f] = calcThreeMarkerFrameSine(SimTK::Vec3(origin[o], origin[o + 1], origin[o + 2]),
                                            SimTK::Vec3(axis[o], axis[o + 1], axis[o + 2]),
                                            SimTK::Vec3(plane[o], plane[o + 1], plane[o + 2]),
                                            sinMinAngle_, X_GcsLcs[f]);
    }
}

}  // namespace jointkin
