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

PropertyInfo makeName(const std::string& doc) {
    return {"name", ValueKind::Name, "", true, "", {}, -1e300, 1e300, doc};
}
PropertyInfo makeLabel(const std::string& name, const std::string& doc) {
    return {name, ValueKind::Label, "", true, "", {}, -1e300, 1e300, doc};
}
PropertyInfo makeNumber(const std::string& name, const std::string& unit, const std::string& def,
                        double lo, double hi, const std::string& doc) {
    return {name, ValueKind::Number, unit, def.empty(), def, {}, lo, hi, doc};
}
PropertyInfo makeChoice(const std::string& name, std::vector<std::string> choices,
                        const std::string& def, const std::string& doc) {
    return {name, ValueKind::Choice, "", def.empty(), def, std::move(choices), -1e300, 1e300, doc};
}

PropertyInfo makeOptionalLabel(const std::string& name, const std::string& doc) {
    return {name, ValueKind::Label, "", false, "", {}, -1e300, 1e300, doc};
}
PropertyInfo makeLabels(const std::string& name, const std::string& doc) {
    return {name, ValueKind::Labels, "", true, "", {}, -1e300, 1e300, doc};
}
PropertyInfo makeText(const std::string& name, const std::string& unit, const std::string& doc) {
    return {name, ValueKind::Text, unit, true, "", {}, -1e300, 1e300, doc};
}
PropertyInfo makeCarrier() {
    return {"segment",
            ValueKind::Name,
            "",
            false,
            "",
            {},
            -1e300,
            1e300,
            "segment whose cluster carries the landmark into every dynamic frame (optional)"};
}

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
    r.add(makeTypeInfo("JointkinModel", "Document",
                       "A model: landmarks, segments with technical and anatomical frames, joints "
                       "with their angle "
                       "conventions. Lengths in metres, angles in degrees in the document.",
                       {makeName("model name"),
                        {"format_version",
                         ValueKind::Integer,
                         "",
                         false,
                         "1",
                         {},
                         1,
                         1,
                         "model format version (1)"}},
                       {{"Description", 0, 1, "free text"},
                        {"Landmarks", 0, 1, "points derived from static-trial markers"},
                        {"Segment", 1, -1, "a rigid segment"},
                        {"Joint", 1, -1, "a joint between two segments"}}));
    r.add(makeTypeInfo("Description", "Documentation", "Free text describing the enclosing item.",
                       {}, {}, true));
    r.add(makeTypeInfo("Landmarks", "Landmarks",
                       "Points of the static trial derived from markers, evaluated in order.", {},
                       {{"<Landmark>", 0, -1, "a landmark"}}));
    r.add(makeTypeInfo(
        "Midpoint", "Landmark", "The mean of two or more points (markers or landmarks above it).",
        {makeName("landmark name, usable wherever a marker name is"),
         makeLabels("points", "markers or earlier landmarks, space separated"), makeCarrier()},
        {}));
    r.add(makeTypeInfo(
        "WeightedPoint", "Landmark",
        "A weighted combination sum_i w_i p_i of two or more points; the weights sum to 1, so the "
        "point does not depend on where the lab's origin is.",
        {makeName("landmark name, usable wherever a marker name is"),
         makeLabels("points", "markers or earlier landmarks, space separated"),
         makeText("weights", "", "one weight per point, space separated, summing to 1"),
         makeCarrier()},
        {}));
    r.add(makeTypeInfo(
        "OffsetPoint", "Landmark",
        "A point at a fixed offset from another point (or from a frame's origin) along the axes of "
        "a segment's technical or anatomical frame in the static trial; the segment carries it.",
        {makeName("landmark name, usable wherever a marker name is"),
         {"segment",
          ValueKind::Name,
          "",
          true,
          "",
          {},
          -1e300,
          1e300,
          "segment whose frame holds the offset; it carries the point into every dynamic frame"},
         makeChoice("frame", {"technical", "anatomical"}, "technical",
                    "the segment frame the offset is expressed in (static posture)"),
         makeOptionalLabel("from",
                           "marker or earlier landmark the offset starts from (default: the "
                           "frame's origin)"),
         makeText("offset_m", "m", "offset 'x y z' along the frame's axes, metres")},
        {}));
    r.add(makeTypeInfo(
        "HipJointCentre", "Landmark",
        "The hip joint centre by a regression on pelvic width (inter-ASIS distance) and depth "
        "(ASIS midpoint to PSIS midpoint) in the ISB pelvis frame (Wu et al. 2002).",
        {makeName("landmark name, usable wherever a marker name is"),
         makeChoice("method", {"bell", "harrington"}, "",
                    "bell: Bell et al. 1990 (width only); harrington: Harrington et al. 2007"),
         makeChoice("side", {"right", "left"}, "", "which hip"),
         makeLabel("asis_right", "right anterior superior iliac spine (marker or landmark)"),
         makeLabel("asis_left", "left anterior superior iliac spine (marker or landmark)"),
         makeLabel("psis_right", "right posterior superior iliac spine (marker or landmark)"),
         makeLabel("psis_left", "left posterior superior iliac spine (marker or landmark)"),
         makeCarrier()},
        {}));
    r.add(makeTypeInfo(
        "Segment", "Segment",
        "A rigid segment: a technical frame from its cluster and an anatomical frame.",
        {makeName("segment name")},
        {{"TechnicalFrame", 1, 1, "the cluster frame (Lcs)"},
         {"AnatomicalFrame", 1, 1, "the anatomical frame (Acs), calibrated on the static trial"}}));
    r.add(makeTypeInfo("TechnicalFrame", "Frame",
                       "The technical frame (Lcs), rebuilt from markers in every frame.", {},
                       {{"<TechnicalFrameRule>", 1, 1, "how the frame is built"}}));
    TypeInfo three = makeTypeInfo(
        "ThreeMarkerFrame", "TechnicalFrameRule",
        "The source document's rule: origin at the origin marker; x = unit(axis - origin); "
        "y = unit((plane - origin) x x); z = unit(x x y).",
        {makeLabel("origin", "origin marker"), makeLabel("axis", "marker the x axis points to"),
         makeLabel("plane", "marker fixing the x-z plane (on the +z side)"),
         makeNumber("min_angle_deg", "deg", "1", 0.001, 89.999,
                    "frames whose markers are within this angle of a line are flagged degenerate")},
        {});
    three.makeFrameRule = makeThreeMarkerRule;
    r.add(std::move(three));
    TypeInfo fit = makeTypeInfo(
        "ClusterFitFrame", "TechnicalFrameRule",
        "A least-squares rigid fit of a cluster of three or more markers (Soderkvist & Wedin "
        "1993). The Lcs is the ThreeMarkerFrame of origin, axis and plane in the static trial; "
        "each frame fits the static shape to the markers present.",
        {makeLabels("markers", "cluster markers, three or more, space separated"),
         makeLabel("origin", "one of markers: origin of the Lcs (as ThreeMarkerFrame)"),
         makeLabel("axis", "one of markers: the Lcs x axis points to it in the static trial"),
         makeLabel("plane", "one of markers: fixes the Lcs x-z plane in the static trial"),
         {"min_markers",
          ValueKind::Integer,
          "",
          false,
          "3",
          {},
          3,
          1000,
          "frames with fewer markers present are flagged missing"},
         makeNumber("min_angle_deg", "deg", "1", 0.001, 89.999,
                    "frames whose present markers are within about this angle of a line are "
                    "flagged degenerate")},
        {});
    fit.makeFrameRule = makeClusterFitRule;
    r.add(std::move(fit));
    r.add(makeTypeInfo("AnatomicalFrame", "Frame",
                       "The anatomical frame (Acs) in the static trial: origin at a point, the "
                       "primary axis exactly along "
                       "its direction, the secondary orthogonalised against it, the third "
                       "completing a right-handed set.",
                       {makeLabel("origin", "marker or landmark")},
                       {{"<PrimaryAxis>", 1, 1, "kept exactly (PrimaryAxis or PrimaryCrossAxis)"},
                        {"<SecondaryAxis>", 1, 1,
                         "orthogonalised against the primary (SecondaryAxis or "
                         "SecondaryCrossAxis)"}}));
    for (const char* role : {"Primary", "Secondary"}) {
        const std::string axis = std::string(role) + "Axis";
        r.add(makeTypeInfo(
            axis, axis, "A frame axis along the direction from one point to another.",
            {makeChoice("axis", {"x", "y", "z"}, "", "which axis of the frame"),
             makeLabel("from", "marker or landmark"), makeLabel("to", "marker or landmark")},
            {}));
        r.add(makeTypeInfo(
            std::string(role) + "CrossAxis", axis,
            "A frame axis along the cross product (first_to - first_from) x (second_to - "
            "second_from), formed before the axis takes its role (primary: kept exactly; "
            "secondary: orthogonalised against the primary).",
            {makeChoice("axis", {"x", "y", "z"}, "", "which axis of the frame"),
             makeLabel("first_from", "marker or landmark: start of the first direction"),
             makeLabel("first_to", "marker or landmark: end of the first direction"),
             makeLabel("second_from", "marker or landmark: start of the second direction"),
             makeLabel("second_to", "marker or landmark: end of the second direction")},
            {}));
    }
    r.add(makeTypeInfo(
        "Joint", "Joint", "The distal segment's anatomical frame in the proximal one's, as angles.",
        {makeName("joint name"),
         {"proximal", ValueKind::Name, "", true, "", {}, -1e300, 1e300, "proximal segment"},
         {"distal", ValueKind::Name, "", true, "", {}, -1e300, 1e300, "distal segment"},
         makeChoice("side", {"right", "left", "none"}, "",
                    "body side (left models mirror right ones)")},
        {{"<AngleConvention>", 1, kMaxAngleSetsPerJoint, "angle sets, one dataset each"}}));
    TypeInfo set = makeTypeInfo(
        "AngleSet", "AngleConvention",
        "An Euler/Cardan sequence of the joint rotation with a clinical name, sign and offset per "
        "angle.",
        {makeName("dataset name"),
         makeChoice("sequence", makeSequenceNames(), "", "rotation axes, first to last"),
         makeChoice("rotation_type", {"body-fixed", "space-fixed"}, "body-fixed",
                    "body-fixed: R = R1 R2 R3 about moving axes; space-fixed: R = R3 R2 R1"),
         makeNumber("gimbal_margin_deg", "deg", "1", 0, 44.999,
                    "frames this close to gimbal lock are flagged"),
         makeChoice("continuous", {"true", "false"}, "false",
                    "true: each frame takes the equivalent angles nearest the previous frame "
                    "(no wrap at +-180 deg)")},
        {{"Angle", 3, 3, "one per rotation, in output column order"}});
    set.makeAngleConvention = makeSequenceConvention;
    r.add(std::move(set));
    r.add(makeTypeInfo(
        "Angle", "Angle", "One clinical angle: clinical = sign * raw + offset.",
        {{"rotation", ValueKind::Integer, "", true, "", {}, 1, 3, "which raw angle (1, 2 or 3)"},
         {"axis",
          ValueKind::Choice,
          "",
          false,
          "",
          {"x", "y", "z"},
          -1e300,
          1e300,
          "the rotation's axis, checked against the sequence (optional)"},
         makeName("clinical name, e.g. flexion"),
         makeChoice("sign", {"1", "-1"}, "", "clinical sign"),
         makeNumber("offset_deg", "deg", "0", -360, 360, "added after the sign"),
         {"positive",
          ValueKind::Text,
          "",
          false,
          "",
          {},
          -1e300,
          1e300,
          "what a positive value means"}},
        {}));
}

}  // namespace jointkin
