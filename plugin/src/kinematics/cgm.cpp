// The CGM building blocks (cgm.h). Metres, radians, Gcs.
#include "jointkin/cgm.h"

#include <cmath>

#include "jointkin/frames.h"
#include "support/numbers.h"

namespace jointkin {
namespace {

const double kMinAxisAngle_rad = kPi / 180;

}  // namespace

bool calcCgmPelvisFrame(const SimTK::Vec3& p_rightAsis, const SimTK::Vec3& p_leftAsis,
                        const SimTK::Vec3& p_sacrum, SimTK::Transform& X_GcsPelvis) {
    const SimTK::Vec3 p_midAsis = (p_rightAsis + p_leftAsis) / 2;
    SimTK::Rotation R_GcsPelvis;
    if (!p_midAsis.isFinite() || !p_sacrum.isFinite() ||
        !calcRotationFromTwoAxes(Axis::Y, p_leftAsis - p_rightAsis, Axis::X, p_midAsis - p_sacrum,
                                 kMinAxisAngle_rad, R_GcsPelvis)) {
        X_GcsPelvis = makeNaNTransform();
        return false;
    }
    X_GcsPelvis = SimTK::Transform(R_GcsPelvis, p_midAsis);
    return true;
}

double calcAsisTrochanterDistance(double legLength_m) {
    return 0.1288 * legLength_m - 0.04856;
}

SimTK::Vec3 calcDavisHipCentreInPelvis(bool rightHip, double meanLegLength_m, double interAsis_m,
                                       double asisTrochanter_m, double markerDiameter_m) {
    const double theta = 0.5, beta = 0.314;
    const double c = 0.115 * meanLegLength_m - 0.0153;
    const double d = asisTrochanter_m + markerDiameter_m / 2;
    const double y = interAsis_m / 2 - c * std::sin(theta);
    return {c * std::cos(theta) * std::sin(beta) - d * std::cos(beta), rightHip ? -y : y,
            -c * std::cos(theta) * std::cos(beta) - d * std::sin(beta)};
}

bool calcChordPoint(const SimTK::Vec3& p_wand, const SimTK::Vec3& p_proximal,
                    const SimTK::Vec3& p_lateral, double offset_m, SimTK::Vec3& p_joint) {
    const SimTK::Vec3 d = p_proximal - p_lateral;
    const SimTK::Vec3 n = SimTK::cross(p_wand - p_lateral, d);
    const double length = d.norm(), nLength = n.norm();
    // NaN inputs fail every comparison below.
    if (!(length > offset_m && offset_m > 0 && nLength > 1e-12 * length * length)) {
        p_joint = SimTK::Vec3(kNaN);
        return false;
    }
    const SimTK::Vec3 u = d / length;
    const SimTK::Vec3 w = SimTK::cross(n / nLength, u);
    // Thales: J on the circle over the diameter lateral-proximal, so the angle
    // at the lateral marker between u and J has cosine offset / length.
    const double cosine = offset_m / length;
    const double sine = std::sqrt(1 - cosine * cosine);
    p_joint = p_lateral + offset_m * (cosine * u + sine * w);
    return true;
}

bool calcCgmLimbRotation(bool right, const SimTK::Vec3& p_proximalJc, const SimTK::Vec3& p_distalJc,
                         const SimTK::Vec3& p_lateral, SimTK::Rotation& R_GcsSegment) {
    const SimTK::Vec3 y = right ? p_distalJc - p_lateral : p_lateral - p_distalJc;
    if (!p_proximalJc.isFinite() || !y.isFinite()) {
        R_GcsSegment = makeNaNTransform().R();
        return false;
    }
    return calcRotationFromTwoAxes(Axis::Z, p_proximalJc - p_distalJc, Axis::Y, y,
                                   kMinAxisAngle_rad, R_GcsSegment);
}

bool calcCgmFootRotation(const SimTK::Vec3& d_toeToHeel, const SimTK::Vec3& y_GcsTibia,
                         SimTK::Rotation& R_GcsFoot) {
    if (!d_toeToHeel.isFinite() || !y_GcsTibia.isFinite()) {
        R_GcsFoot = makeNaNTransform().R();
        return false;
    }
    return calcRotationFromTwoAxes(Axis::Z, d_toeToHeel, Axis::Y, y_GcsTibia, kMinAxisAngle_rad,
                                   R_GcsFoot);
}

}  // namespace jointkin
