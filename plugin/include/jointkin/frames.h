// Segment frames from points. Metres, lab frame (Gcs). Notation: docs/notation.md.
#pragma once

#include <SimTKcommon.h>

#include "jointkin/rotation_sequence.h"

namespace jointkin {

/// Why a frame could not be built in one sample of a trial. Bit mask.
enum FrameFlag : unsigned char {
    FrameOk = 0,
    FrameMissingMarker = 1,  ///< a marker the rule needs is NaN in this frame
    FrameDegenerate = 2,     ///< markers coincide or are (nearly) collinear
};

/// The source document's three-marker rule, returning X_GcsLcs:
/// origin at p_origin; x = unit(p_axis - p_origin);
/// y = unit((p_plane - p_origin) x x); z = unit(x x y).
/// Rotation columns are the unit axes in Gcs. Returns FrameDegenerate if an
/// edge is shorter than 1e-9 m or the angle at the origin between the two edges
/// is within `minAngle_rad` of 0 or pi; FrameMissingMarker if any input is NaN.
/// X_GcsLcs is NaN whenever the result is not FrameOk.
FrameFlag calcThreeMarkerFrame(const SimTK::Vec3& p_origin, const SimTK::Vec3& p_axis,
                               const SimTK::Vec3& p_plane, double minAngle_rad,
                               SimTK::Transform& X_GcsLcs);

/// calcThreeMarkerFrame() with the limit given as sin(minAngle_rad), for
/// callers that build many frames with one limit.
FrameFlag calcThreeMarkerFrameSine(const SimTK::Vec3& p_origin, const SimTK::Vec3& p_axis,
                                   const SimTK::Vec3& p_plane, double sinMinAngle,
                                   SimTK::Transform& X_GcsLcs);

/// A right-handed rotation whose `primary` axis is along d_primary exactly and
/// whose `secondary` axis lies in the plane of d_primary and d_secondary, on
/// the side of d_secondary (Gram-Schmidt in the declared order). The third
/// axis completes the right-handed set. Directions in any common frame; the
/// result's columns are expressed in that frame. Returns false (and a NaN
/// rotation) if either direction is zero or they are parallel within
/// `minAngle_rad`.
bool calcRotationFromTwoAxes(Axis primary, const SimTK::Vec3& d_primary, Axis secondary,
                             const SimTK::Vec3& d_secondary, double minAngle_rad,
                             SimTK::Rotation& R);

/// A Transform whose every element is NaN (the "no pose" value).
SimTK::Transform makeNaNTransform();

/// The pelvis frame of the ISB recommendation (Wu et al. 2002, J Biomech
/// 35:543-548), returning X_GcsPelvis: origin at the midpoint of the two ASIS;
/// Z = unit(RASIS - LASIS), to the right; X orthogonal to Z in the plane of
/// both ASIS and the PSIS midpoint, pointing anteriorly; Y = Z x X, cranially.
/// Returns false (NaN pose) if the ASIS or the two midpoints are closer than
/// 1e-9 m, or the PSIS midpoint lies within 1 degree of the inter-ASIS line.
bool calcIsbPelvisFrame(const SimTK::Vec3& p_rightAsis, const SimTK::Vec3& p_leftAsis,
                        const SimTK::Vec3& p_rightPsis, const SimTK::Vec3& p_leftPsis,
                        SimTK::Transform& X_GcsPelvis);

/// Published hip joint centre regressions on pelvic width and depth.
enum class HipRegression {
    Bell,        ///< Bell, Pedersen & Brand 1990
    Harrington,  ///< Harrington, Zavatsky, Lawson, Yuan & Theologis 2007
};

/// The hip joint centre in the ISB pelvis frame (calcIsbPelvisFrame; X
/// anterior, Y cranial, Z right, origin at the ASIS midpoint), metres, from
/// the pelvic width PW (distance between the ASIS) and the pelvic depth PD
/// (distance between the ASIS midpoint and the PSIS midpoint). The left hip is
/// the right one with Z negated. See frames.cpp for the coefficients.
SimTK::Vec3 calcHipJointCentreInPelvis(HipRegression method, bool rightHip, double pelvicWidth_m,
                                       double pelvicDepth_m);

/// p_GcsHjc, the hip joint centre in the lab from the four pelvis landmarks.
/// Only the PSIS midpoint enters (the pelvis plane and the depth), so with
/// one sacral marker pass it as both PSIS, as Davis et al. (1991) and Plug-in
/// Gait let the sacrum stand for the PSIS midpoint. Returns false (NaN point)
/// if the pelvis frame cannot be built.
bool calcHipJointCentre(HipRegression method, bool rightHip, const SimTK::Vec3& p_rightAsis,
                        const SimTK::Vec3& p_leftAsis, const SimTK::Vec3& p_rightPsis,
                        const SimTK::Vec3& p_leftPsis, SimTK::Vec3& p_GcsHjc);

}  // namespace jointkin
