// Segment frames from points. Notation: docs/notation.md.
#include "jointkin/frames.h"

#include <cmath>

#include "kinematics/frame_columns.h"
#include "support/numbers.h"

namespace jointkin {
namespace {
SimTK::Rotation makeRotationFromColumns(const SimTK::Vec3& x, const SimTK::Vec3& y,
                                        const SimTK::Vec3& z) {
    const SimTK::Mat33 m(x[0], y[0], z[0],  //
                         x[1], y[1], z[1],  //
                         x[2], y[2], z[2]);
    return SimTK::Rotation(m, true);  // orthonormal by construction
}
}  // namespace

namespace {
// Note SimTK::Mat33(x) would be diag(x), not all-x.
SimTK::Rotation makeNaNRotation() {
    SimTK::Mat33 m;
    m.setToNaN();
    return SimTK::Rotation(m, true);
}
}  // namespace

SimTK::Transform makeNaNTransform() {
    return SimTK::Transform(makeNaNRotation(), SimTK::Vec3(kNaN));
}

FrameFlag calcThreeMarkerFrame(const SimTK::Vec3& p_origin, const SimTK::Vec3& p_axis,
                               const SimTK::Vec3& p_plane, double minAngle_rad,
                               SimTK::Transform& X_GcsLcs) {
    return calcThreeMarkerFrameSine(p_origin, p_axis, p_plane, std::sin(minAngle_rad), X_GcsLcs);
}

FrameFlag calcThreeMarkerFrameSine(const SimTK::Vec3& p_origin, const SimTK::Vec3& p_axis,
                                   const SimTK::Vec3& p_plane, double sinMinAngle,
                                   SimTK::Transform& X_GcsLcs) {
    // Written out in scalars: this runs for every segment of every frame.
    // Four square roots and divides per frame, no more (the column kernel
    // does the same operations, frame_columns.cpp): the plane edge and the
    // angle are tested on squared lengths, and z = x x y is not normalised,
    // since x and y are unit and orthogonal to rounding (|z| = 1 to a few
    // ulp, docs/data-path.md).
    const double u0 = p_axis[0] - p_origin[0], u1 = p_axis[1] - p_origin[1],
                 u2 = p_axis[2] - p_origin[2];
    const double w0 = p_plane[0] - p_origin[0], w1 = p_plane[1] - p_origin[1],
                 w2 = p_plane[2] - p_origin[2];
    const double lu = std::sqrt(u0 * u0 + u1 * u1 + u2 * u2);
    const double lw2 = w0 * w0 + w1 * w1 + w2 * w2;
    const double iu = 1 / lu;
    const double x0 = u0 * iu, x1 = u1 * iu, x2 = u2 * iu;  // x = unit(axis - origin)
    // c = w x x, |c| = |w| sin(angle at the origin)
    const double c0 = w1 * x2 - w2 * x1, c1 = w2 * x0 - w0 * x2, c2 = w0 * x1 - w1 * x0;
    const double lc2 = c0 * c0 + c1 * c1 + c2 * c2;
    // One test catches NaN markers too: every comparison with NaN is false.
    if (!(lu >= kMinEdge_m && lw2 >= kMinEdge_m * kMinEdge_m &&
          lc2 >= lw2 * (sinMinAngle * sinMinAngle))) {
        X_GcsLcs = makeNaNTransform();
        return p_origin.isFinite() && p_axis.isFinite() && p_plane.isFinite() ? FrameDegenerate
                                                                              : FrameMissingMarker;
    }
    const double ic = 1 / std::sqrt(lc2);
    const double y0 = c0 * ic, y1 = c1 * ic, y2 = c2 * ic;  // y = unit(c)
    const SimTK::Mat33 R(x0, y0, x1 * y2 - x2 * y1,         // z = x x y
                         x1, y1, x2 * y0 - x0 * y2,         //
                         x2, y2, x0 * y1 - x1 * y0);
    X_GcsLcs = SimTK::Transform(SimTK::Rotation(R, true), p_origin);
    return FrameOk;
}

bool calcRotationFromTwoAxes(Axis primary, const SimTK::Vec3& d_primary, Axis secondary,
                             const SimTK::Vec3& d_secondary, double minAngle_rad,
                             SimTK::Rotation& R) {
    const int p = static_cast<int>(primary), s = static_cast<int>(secondary);
    const int t = 3 - p - s;
    const double lp = d_primary.norm(), ls = d_secondary.norm();
    const SimTK::Vec3 ep = d_primary / lp;
    // (p, s, t) cyclic: e_t = e_p x e_s; otherwise (s, p, t) is cyclic and
    // e_t = e_s x e_p. Either way the secondary axis is then e_t x e_p or
    // e_p x e_t, the component of d_secondary orthogonal to e_p.
    const bool cyclic = (p + 1) % 3 == s;
    const SimTK::Vec3 tRaw = cyclic ? SimTK::cross(ep, d_secondary) : SimTK::cross(d_secondary, ep);
    const double lt = tRaw.norm();
    if (p == s || !(lp > 0 && ls > 0 && lt >= ls * std::sin(minAngle_rad))) {
        R = makeNaNRotation();
        return false;
    }
    const SimTK::Vec3 et = tRaw / lt;
    const SimTK::Vec3 es = cyclic ? SimTK::cross(et, ep) : SimTK::cross(ep, et);
    SimTK::Vec3 cols[3];
    cols[p] = ep;
    cols[s] = es / es.norm();
    cols[t] = et;
    R = makeRotationFromColumns(cols[0], cols[1], cols[2]);
    return true;
}

bool calcIsbPelvisFrame(const SimTK::Vec3& p_rightAsis, const SimTK::Vec3& p_leftAsis,
                        const SimTK::Vec3& p_rightPsis, const SimTK::Vec3& p_leftPsis,
                        SimTK::Transform& X_GcsPelvis) {
    const SimTK::Vec3 p_midAsis = (p_rightAsis + p_leftAsis) / 2;
    const SimTK::Vec3 p_midPsis = (p_rightPsis + p_leftPsis) / 2;
    SimTK::Rotation R_GcsPelvis;
    if (!((p_rightAsis - p_leftAsis).norm() >= kMinEdge_m &&
          (p_midAsis - p_midPsis).norm() >= kMinEdge_m) ||
        !calcRotationFromTwoAxes(Axis::Z, p_rightAsis - p_leftAsis, Axis::X, p_midAsis - p_midPsis,
                                 kPi / 180, R_GcsPelvis)) {
        X_GcsPelvis = makeNaNTransform();
        return false;
    }
    X_GcsPelvis = SimTK::Transform(R_GcsPelvis, p_midAsis);
    return true;
}

// Both regressions give the hip centre of the right hip from the ASIS
// midpoint, in the ISB pelvis frame (X anterior, Y cranial, Z right); the left
// hip takes -Z. PW = inter-ASIS distance, PD = ASIS-midpoint to PSIS-midpoint
// distance.
// - Bell A.L., Pedersen D.R. & Brand R.A. (1990), "A comparison of the accuracy
//   of several hip center location prediction methods", J Biomech
//   23(6):617-621: X = -0.19 PW, Y = -0.30 PW, Z = +0.36 PW, as used by
//   Leardini et al. 1999 and Harrington et al. 2007 to compare methods (the
//   same study in Bell, Brand & Pedersen 1989, Hum Mov Sci 8:3-16, gives it
//   from the ASIS: 30% PW distal, 14% PW medial, 22% PW posterior).
// - Harrington M.E., Zavatsky A.B., Lawson S.E.M., Yuan Z. & Theologis T.N.
//   (2007), "Prediction of the hip joint centre in adults, children, and
//   patients with cerebral palsy based on magnetic resonance imaging", J
//   Biomech 40(3):595-602, its single-variable equations in mm:
//   X = -0.24 PD - 9.9, Y = -0.30 PW - 10.9, Z = +(0.33 PW + 7.3).
// Neither corrects for marker radius or skin: the landmarks are taken as the
// bony points.
SimTK::Vec3 calcHipJointCentreInPelvis(HipRegression method, bool rightHip, double pelvicWidth_m,
                                       double pelvicDepth_m) {
    const double side = rightHip ? 1 : -1;
    const double PW = pelvicWidth_m, PD = pelvicDepth_m;
    switch (method) {
        case HipRegression::Bell:
            return {-0.19 * PW, -0.30 * PW, side * 0.36 * PW};
        case HipRegression::Harrington:
            return {-0.24 * PD - 0.0099, -0.30 * PW - 0.0109, side * (0.33 * PW + 0.0073)};
    }
    return SimTK::Vec3(kNaN);
}

bool calcHipJointCentre(HipRegression method, bool rightHip, const SimTK::Vec3& p_rightAsis,
                        const SimTK::Vec3& p_leftAsis, const SimTK::Vec3& p_rightPsis,
                        const SimTK::Vec3& p_leftPsis, SimTK::Vec3& p_GcsHjc) {
    SimTK::Transform X_GcsPelvis;
    if (!calcIsbPelvisFrame(p_rightAsis, p_leftAsis, p_rightPsis, p_leftPsis, X_GcsPelvis)) {
        p_GcsHjc = SimTK::Vec3(kNaN);
        return false;
    }
    const double PW = (p_rightAsis - p_leftAsis).norm();
    const double PD = (X_GcsPelvis.p() - (p_rightPsis + p_leftPsis) / 2).norm();
    p_GcsHjc = X_GcsPelvis * calcHipJointCentreInPelvis(method, rightHip, PW, PD);
    return true;
}

}  // namespace jointkin
