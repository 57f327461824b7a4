// The model's document types: one row per element a model may hold, with the
// factories of the frame rules and angle conventions. A new frame rule or
// angle convention is a file of its own in kinematics/ plus one row here.
#include <algorithm>
#include <memory>
#include <optional>

#include "documents/builtin_types.h"
#include "jointkin/cluster_fit_frame.h"
#include "jointkin/document.h"
#include "jointkin/error.h"
#include "jointkin/model.h"
#include "jointkin/sequence_convention.h"
#include "jointkin/three_marker_frame.h"

namespace jointkin {
namespace {

const char* const kLandmarkName = "landmark name, usable wherever a marker name is";
const char* const kPoints = "markers or earlier landmarks, space separated";
const char* const kCarrier =
    "segment whose cluster carries the landmark into every dynamic frame (optional)";

std::vector<std::string> makeSequenceNames() {
    return {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"};
}

std::shared_ptr<const TechnicalFrameRule> makeThreeMarkerRule(const Element& e) {
    return std::make_shared<ThreeMarkerFrameRule>(e.getText("origin"), e.getText("axis"),
                                                  e.getText("plane"), e.getAngle("min_angle_deg"));
}

std::shared_ptr<const TechnicalFrameRule> makeClusterFitRule(const Element& e) {
    const std::vector<std::string> markers = e.getLabels("markers");
    if (markers.size() < 3)
        throw Error(e.at("markers"), "a ClusterFitFrame needs at least three markers, found " +
                                         std::to_string(markers.size()));
    for (const char* role : {"origin", "axis", "plane"})
        if (std::find(markers.begin(), markers.end(), e.getText(role)) == markers.end())
            throw Error(e.at(role), std::string(role) + " '" + e.getText(role) +
                                        "' is not one of the cluster's markers");
    const std::string &origin = e.getText("origin"), &axis = e.getText("axis"),
                      &plane = e.getText("plane");
    if (origin == axis || origin == plane || axis == plane)
        throw Error(e.at(), "origin, axis and plane must be three different markers");
    const long minMarkers = e.getInteger("min_markers");
    if (minMarkers > static_cast<long>(markers.size()))
        throw Error(e.at("min_markers"), "min_markers " + std::to_string(minMarkers) +
                                             " exceeds the cluster's " +
                                             std::to_string(markers.size()) + " markers");
    return std::make_shared<ClusterFitFrameRule>(
        markers, origin, axis, plane, static_cast<int>(minMarkers), e.getAngle("min_angle_deg"));
}

std::shared_ptr<const AngleConvention> makeSequenceConvention(const Element& e) {
    const std::optional<RotationSequence> s =
        RotationSequence::parse(e.getText("sequence"), e.getText("rotation_type"));
    if (!s)
        throw Error(e.at("sequence"),
                    "not one of the twelve sequences");  // the choice list prevents it
    return std::make_shared<SequenceConvention>(*s);
}

}  // namespace

void registerModelTypes(Registry& r) {
    r.add(TypeBuilder("JointkinModel", "Document")
              .doc("A model: landmarks, segments with technical and anatomical frames, joints "
                   "with their angle conventions. Lengths in metres, angles in degrees in the "
                   "document.")
              .name("name", "model name")
              .integer("format_version", "model format version (1)")
              .byDefault("1")
              .range(1, 1)
              .child("Description", 0, 1, "free text")
              .child("Landmarks", 0, 1, "points derived from static-trial markers")
              .child("Segment", 1, kAnyNumber, "a rigid segment")
              .child("Joint", 1, kAnyNumber, "a joint between two segments"));
    r.add(TypeBuilder("Description", "Documentation")
              .doc("Free text describing the enclosing item.")
              .takesText());
    r.add(TypeBuilder("Landmarks", "Landmarks")
              .doc("Points of the static trial derived from markers, evaluated in order.")
              .child("<Landmark>", 0, kAnyNumber, "a landmark"));

    // Landmarks: each kind is also built by ModelBuilder::buildLandmark and
    // evaluated in kinematics.cpp (LandmarkDef::Kind).
    r.add(TypeBuilder("Midpoint", "Landmark")
              .doc("The mean of two or more points (markers or landmarks above it).")
              .name("name", kLandmarkName)
              .labels("points", kPoints)
              .name("segment", kCarrier)
              .optional());
    r.add(TypeBuilder("WeightedPoint", "Landmark")
              .doc("A weighted combination sum_i w_i p_i of two or more points; the weights sum "
                   "to 1, so the point does not depend on where the lab's origin is.")
              .name("name", kLandmarkName)
              .labels("points", kPoints)
              .text("weights", "one weight per point, space separated, summing to 1")
              .name("segment", kCarrier)
              .optional());
    r.add(TypeBuilder("OffsetPoint", "Landmark")
              .doc("A point at a fixed offset from another point (or from a frame's origin) "
                   "along the axes of a segment's technical or anatomical frame in the static "
                   "trial; the segment carries it.")
              .name("name", kLandmarkName)
              .name("segment",
                    "segment whose frame holds the offset; it carries the point "
                    "into every dynamic frame")
              .choice("frame", {"technical", "anatomical"},
                      "the segment frame the offset is expressed in (static posture)")
              .byDefault("technical")
              .label("from",
                     "marker or earlier landmark the offset starts from (default: the "
                     "frame's origin)")
              .optional()
              .text("offset_m", "offset 'x y z' along the frame's axes, metres")
              .unit("m"));
    r.add(TypeBuilder("HipJointCentre", "Landmark")
              .doc("The hip joint centre by a regression on pelvic width (inter-ASIS distance) "
                   "and depth (ASIS midpoint to PSIS midpoint) in the ISB pelvis frame (Wu et "
                   "al. 2002).")
              .name("name", kLandmarkName)
              .choice("method", {"bell", "harrington"},
                      "bell: Bell et al. 1990 (width only); harrington: Harrington et al. 2007")
              .choice("side", {"right", "left"}, "which hip")
              .label("asis_right", "right anterior superior iliac spine (marker or landmark)")
              .label("asis_left", "left anterior superior iliac spine (marker or landmark)")
              .label("psis_right", "right posterior superior iliac spine (marker or landmark)")
              .label("psis_left", "left posterior superior iliac spine (marker or landmark)")
              .name("segment", kCarrier)
              .optional());

    r.add(TypeBuilder("Segment", "Segment")
              .doc("A rigid segment: a technical frame from its cluster and an anatomical frame.")
              .name("name", "segment name")
              .child("TechnicalFrame", 1, 1, "the cluster frame (Lcs)")
              .child("AnatomicalFrame", 1, 1,
                     "the anatomical frame (Acs), calibrated on the static trial"));
    r.add(TypeBuilder("TechnicalFrame", "Frame")
              .doc("The technical frame (Lcs), rebuilt from markers in every frame.")
              .child("<TechnicalFrameRule>", 1, 1, "how the frame is built"));

    // Frame rules: each in a file of its own in kinematics/.
    r.add(TypeBuilder("ThreeMarkerFrame", "TechnicalFrameRule")
              .doc("The source document's rule: origin at the origin marker; x = unit(axis - "
                   "origin); y = unit((plane - origin) x x); z = unit(x x y).")
              .label("origin", "origin marker")
              .label("axis", "marker the x axis points to")
              .label("plane", "marker fixing the x-z plane (on the +z side)")
              .number("min_angle_deg", "deg",
                      "frames whose markers are within this angle of a line are flagged "
                      "degenerate")
              .byDefault("1")
              .range(0.001, 89.999)
              .frameRule(makeThreeMarkerRule));
    r.add(TypeBuilder("ClusterFitFrame", "TechnicalFrameRule")
              .doc("A least-squares rigid fit of a cluster of three or more markers (Soderkvist "
                   "& Wedin 1993). The Lcs is the ThreeMarkerFrame of origin, axis and plane in "
                   "the static trial; each frame fits the static shape to the markers present.")
              .labels("markers", "cluster markers, three or more, space separated")
              .label("origin", "one of markers: origin of the Lcs (as ThreeMarkerFrame)")
              .label("axis", "one of markers: the Lcs x axis points to it in the static trial")
              .label("plane", "one of markers: fixes the Lcs x-z plane in the static trial")
              .integer("min_markers", "frames with fewer markers present are flagged missing")
              .byDefault("3")
              .range(3, 1000)
              .number("min_angle_deg", "deg",
                      "frames whose present markers are within about this angle of a line are "
                      "flagged degenerate")
              .byDefault("1")
              .range(0.001, 89.999)
              .frameRule(makeClusterFitRule));

    r.add(TypeBuilder("AnatomicalFrame", "Frame")
              .doc("The anatomical frame (Acs) in the static trial: origin at a point, the "
                   "primary axis exactly along its direction, the secondary orthogonalised "
                   "against it, the third completing a right-handed set.")
              .label("origin", "marker or landmark")
              .child("<PrimaryAxis>", 1, 1, "kept exactly (PrimaryAxis or PrimaryCrossAxis)")
              .child("<SecondaryAxis>", 1, 1,
                     "orthogonalised against the primary (SecondaryAxis or SecondaryCrossAxis)"));
    for (const char* role : {"Primary", "Secondary"}) {
        const std::string axis = std::string(role) + "Axis";
        r.add(TypeBuilder(axis, axis)
                  .doc("A frame axis along the direction from one point to another.")
                  .choice("axis", {"x", "y", "z"}, "which axis of the frame")
                  .label("from", "marker or landmark")
                  .label("to", "marker or landmark"));
        r.add(TypeBuilder(std::string(role) + "CrossAxis", axis)
                  .doc("A frame axis along the cross product (first_to - first_from) x "
                       "(second_to - second_from), formed before the axis takes its role "
                       "(primary: kept exactly; secondary: orthogonalised against the primary).")
                  .choice("axis", {"x", "y", "z"}, "which axis of the frame")
                  .label("first_from", "marker or landmark: start of the first direction")
                  .label("first_to", "marker or landmark: end of the first direction")
                  .label("second_from", "marker or landmark: start of the second direction")
                  .label("second_to", "marker or landmark: end of the second direction"));
    }

    r.add(
        TypeBuilder("Joint", "Joint")
            .doc("The distal segment's anatomical frame in the proximal one's, as angles.")
            .name("name", "joint name")
            .name("proximal", "proximal segment")
            .name("distal", "distal segment")
            .choice("side", {"right", "left", "none"}, "body side (left models mirror right ones)")
            .child("<AngleConvention>", 1, kMaxAngleSetsPerJoint, "angle sets, one dataset each"));
    // Angle conventions: each in a file of its own in kinematics/. The
    // builder adds name, gimbal_margin_deg, continuous and the Angle slot.
    r.add(TypeBuilder("AngleSet", "AngleConvention")
              .doc("An Euler/Cardan sequence of the joint rotation with a clinical name, sign "
                   "and offset per angle.")
              .choice("sequence", makeSequenceNames(), "rotation axes, first to last")
              .choice("rotation_type", {"body-fixed", "space-fixed"},
                      "body-fixed: R = R1 R2 R3 about moving axes; space-fixed: R = R3 R2 R1")
              .byDefault("body-fixed")
              .angleConvention(makeSequenceConvention));
    r.add(TypeBuilder("Angle", "Angle")
              .doc("One clinical angle: clinical = sign * raw + offset.")
              .integer("rotation", "which raw angle (1, 2 or 3)")
              .range(1, 3)
              .choice("axis", {"x", "y", "z"},
                      "the rotation's axis, checked against the sequence (optional)")
              .optional()
              .name("name", "clinical name, e.g. flexion")
              .choice("sign", {"1", "-1"}, "clinical sign")
              .number("offset_deg", "deg", "added after the sign")
              .byDefault("0")
              .range(-360, 360)
              .text("positive", "what a positive value means")
              .optional());

    registerCgmTypes(r);  // the Conventional Gait Model's frame rules (cgm_types.cpp)
}

}  // namespace jointkin
