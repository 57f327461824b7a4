// Segment frames from points. Notation: docs/notation.md.
#include "jointkin/frames.h"

#include <cmath>
#include <limits>

namespace jointkin {
namespace {
constexpr double kMinEdge_m = 1e-9;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool isFinite(const SimTK::Vec3& v) {
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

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
    if (!isFinite(p_origin) || !isFinite(p_axis) || !isFinite(p_plane)) {
        X_GcsLcs = makeNaNTransform();
        return FrameMissingMarker;
    }
    const SimTK::Vec3 u = p_axis - p_origin, w = p_plane - p_origin;
    const double lu = u.norm(), lw = w.norm();
    const SimTK::Vec3 x = u / lu;
    const SimTK::Vec3 c = SimTK::cross(w, x);  // |c| = lw * sin(angle at origin)
    const double lc = c.norm();
    if (!(lu >= kMinEdge_m && lw >= kMinEdge_m && lc >= lw * sinMinAngle)) {
        X_GcsLcs = makeNaNTransform();
        return FrameDegenerate;
    }
    const SimTK::Vec3 y = c / lc;
    const SimTK::Vec3 zRaw = SimTK::cross(x, y);
    const SimTK::Vec3 z = zRaw / zRaw.norm();
    X_GcsLcs = SimTK::Transform(makeRotationFromColumns(x, y, z), p_origin);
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

}  // namespace jointkin
