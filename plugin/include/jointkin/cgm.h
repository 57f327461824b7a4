// The building blocks of the Conventional Gait Model (CGM1, Vicon's Plug-in
// Gait lower body), written from the published method: Davis, Ounpuu,
// Tyburski & Gage 1991 (Hum Mov Sci 10:575-587) for the pelvis and the hip
// joint centre, Kadaba, Ramakrishnan & Wootten 1990 (J Orthop Res 8:383-392)
// for the segment axes, and Baker, Leboeuf, Reay & Sangeux 2018 ("The
// conventional gait model: success and limitations", Handbook of Human Motion)
// for the chord function and the foot offsets. docs/cgm.md states every
// construction and what was checked against Vicon's own output.
//
// Every CGM frame has X anterior, Y to the subject's LEFT (on both sides) and
// Z proximal (the foot: Z from the toe towards the heel, X upward). Metres,
// radians, lab frame (Gcs). Notation: docs/notation.md.
#pragma once

#include <SimTKcommon.h>

namespace jointkin {

/// The CGM pelvis, returning X_GcsPelvis: origin at the ASIS midpoint; Y
/// exactly from RASI to LASI; X orthogonal to Y in the plane of both ASIS and
/// p_sacrum (the SACR marker or the PSIS midpoint), anterior; Z = X x Y,
/// cranial. Returns false (NaN pose) when a point is NaN, the ASIS coincide or
/// the sacrum lies within 1 degree of the inter-ASIS line.
bool calcCgmPelvisFrame(const SimTK::Vec3& p_rightAsis, const SimTK::Vec3& p_leftAsis,
                        const SimTK::Vec3& p_sacrum, SimTK::Transform& X_GcsPelvis);

/// The ASIS-to-greater-trochanter distance (m) the CGM uses when it was not
/// measured: 0.1288 * legLength - 0.04856 m (Davis et al. 1991).
double calcAsisTrochanterDistance(double legLength_m);

/// The hip joint centre in the CGM pelvis frame (calcCgmPelvisFrame), metres,
/// by the regression of Davis et al. 1991: with C = 0.115 L - 0.0153 m (L the
/// mean leg length of both sides), theta = 0.5 rad, beta = 0.314 rad,
/// d = asisTrochanter + markerDiameter / 2 and a = interAsis / 2,
///   x = C cos(theta) sin(beta) - d cos(beta),
///   y = +-(a - C sin(theta))  (+ left hip, - right hip),
///   z = -C cos(theta) cos(beta) - d sin(beta).
SimTK::Vec3 calcDavisHipCentreInPelvis(bool rightHip, double meanLegLength_m, double interAsis_m,
                                       double asisTrochanter_m, double markerDiameter_m);

/// The chord function: the joint centre J in the plane of p_wand, p_proximal
/// and p_lateral, at `offset_m` (half the joint width plus the marker radius)
/// from the lateral marker, such that the lateral marker and the proximal
/// joint centre subtend a right angle at J: |J - lateral| = offset and
/// (proximal - J) . (lateral - J) = 0. Of the two such points J is the one on
/// the side n x (proximal - lateral) of the line lateral-proximal, with
/// n = (wand - lateral) x (proximal - lateral). The knee: wand THI, proximal
/// the hip centre, lateral KNE; the ankle: TIB, the knee centre, ANK. Returns
/// false (NaN point) when a point is NaN, the three are collinear or the
/// proximal centre is not farther than `offset_m` from the lateral marker.
bool calcChordPoint(const SimTK::Vec3& p_wand, const SimTK::Vec3& p_proximal,
                    const SimTK::Vec3& p_lateral, double offset_m, SimTK::Vec3& p_joint);

/// A CGM femur or tibia, returning R_GcsSegment: Z exactly from the distal to
/// the proximal joint centre; Y along the distal joint centre minus the lateral
/// marker on the right side (lateral marker minus joint centre on the left,
/// so Y points left on both), orthogonalised against Z; X = Y x Z, anterior.
/// The femur: proximal the hip centre, distal the knee centre, lateral KNE; the
/// tibia: the knee centre, the ankle centre, ANK. Returns false (NaN) when
/// the directions vanish or lie within 1 degree of each other.
bool calcCgmLimbRotation(bool right, const SimTK::Vec3& p_proximalJc, const SimTK::Vec3& p_distalJc,
                         const SimTK::Vec3& p_lateral, SimTK::Rotation& R_GcsSegment);

/// A CGM foot, returning R_GcsFoot: Z exactly along d_toeToHeel (from the toe
/// marker towards the ankle centre, or towards the heel), Y the tibia's Y
/// orthogonalised against it, X = Y x Z (upward in a standing foot). Returns
/// false (NaN) when the directions vanish or lie within 1 degree.
bool calcCgmFootRotation(const SimTK::Vec3& d_toeToHeel, const SimTK::Vec3& y_GcsTibia,
                         SimTK::Rotation& R_GcsFoot);

}  // namespace jointkin
