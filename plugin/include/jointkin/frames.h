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

}  // namespace jointkin
