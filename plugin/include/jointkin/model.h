// The constant model: segments, landmarks, joints and their angle conventions.
// Plain types, filled by model_xml.h; per-trial results live in kinematics.h.
// Lengths in metres, angles in radians. Notation: docs/notation.md.
#pragma once

#include <SimTKcommon.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "jointkin/frames.h"
#include "jointkin/rotation_sequence.h"
#include "jointkin/rules.h"

namespace jointkin {

/// Where a model item was declared, for error messages.
struct SourceLocation {
    std::string file;
    int line = 0;
};

enum class Side { None, Right, Left };
const char* toString(Side side);

/// A point of the static trial: a marker, or a landmark derived from points.
/// Landmarks are evaluated once, in the static trial (metres, Gcs), in
/// declaration order. A landmark with a carrier `segment` is also stored in
/// that segment's Lcs at calibration, so it follows the segment's cluster
/// through every dynamic frame (a virtual marker, e.g. a joint centre).
struct LandmarkDef {
    enum class Kind {
        Midpoint,        ///< mean of `points`
        WeightedPoint,   ///< sum of weights[i] * points[i]; the weights sum to 1
        OffsetPoint,     ///< points[0] (or the frame's origin) + offset_m in a segment frame
        HipJointCentre,  ///< pelvis regression; points = RASIS, LASIS, RPSIS, LPSIS
    };
    /// The frame an OffsetPoint's offset is expressed in.
    enum class Frame { Technical, Anatomical };

    std::string name;
    Kind kind = Kind::Midpoint;
    std::vector<std::string> points;  ///< marker or earlier landmark names
    std::vector<double> weights;      ///< WeightedPoint: one per point
    /// Carrier segment (index into Model::segments), -1 for a static-only
    /// point. For an OffsetPoint it is also the segment whose frame holds the
    /// offset.
    int segment = -1;
    Frame frame = Frame::Technical;                    ///< OffsetPoint
    SimTK::Vec3 offset_m{0};                           ///< OffsetPoint, in `frame` of `segment`
    HipRegression method = HipRegression::Harrington;  ///< HipJointCentre
    Side side = Side::None;                            ///< HipJointCentre: Right or Left
    SourceLocation where;
};

/// A direction from one point to another (marker or landmark names), or the
/// cross product of two such directions:
/// (to - from) x (to2 - from2) when from2 is not empty.
struct AxisDef {
    Axis label = Axis::X;  ///< which axis of the frame this direction defines
    std::string from, to;
    std::string from2, to2;  ///< second direction of a cross-product axis, else empty
    SourceLocation where;

    bool isCross() const { return !from2.empty(); }
};

/// The anatomical frame (Acs) of a segment in the static trial: origin at a
/// point, the primary axis exactly along its direction, the secondary axis
/// orthogonalised against it, the third completing a right-handed set. A
/// cross-product axis is formed first and then takes its declared role.
struct AnatomicalFrameDef {
    std::string origin;
    AxisDef primary, secondary;
    SourceLocation where;
};

struct SegmentDef {
    std::string name;
    std::shared_ptr<const TechnicalFrameRule> technical;
    AnatomicalFrameDef anatomical;
    SourceLocation where;
};

/// One clinical angle: column `c` of an angle set is
/// clinical = sign * q[rotation] + offset, with q the raw sequence angles.
struct AngleDef {
    int rotation = 0;  ///< 0, 1, 2: which rotation of the sequence
    std::string name;  ///< clinical name, e.g. "flexion"
    double sign = 1;   ///< +1 or -1
    double offset_rad = 0;
    std::string positive;  ///< what a positive value means, e.g. "knee flexed"
    SourceLocation where;
};

/// Angles of the distal Acs in the proximal Acs in one convention.
struct AngleSetDef {
    std::string name;  ///< dataset name, e.g. "grood_suntay"
    std::shared_ptr<const AngleConvention> convention;
    std::array<AngleDef, 3> angles;  ///< output column order
    double gimbalMargin_rad = 0;     ///< flag frames this close to a singularity
    /// Frame by frame, take the equivalent angles nearest the previous valid
    /// frame (AngleConvention::calcNearestEquivalent) instead of the principal
    /// ranges, so a rotation past +-180 deg does not wrap. The first valid
    /// frame of a trial is in the principal ranges.
    bool continuous = false;
    SourceLocation where;

    /// The sequence of a SequenceConvention, nullptr for other conventions.
    const RotationSequence* findSequence() const;
};

/// At most this many angle sets per joint (one flag bit each).
constexpr int kMaxAngleSetsPerJoint = 6;

struct JointDef {
    std::string name;
    int proximal = -1, distal = -1;  ///< indices into Model::segments
    Side side = Side::None;
    std::vector<AngleSetDef> angleSets;
    SourceLocation where;
};

struct Model {
    std::string name;
    std::string description;
    std::string sourceFile;  ///< path the model was read from
    std::string sourceText;  ///< the XML text, kept for provenance
    /// Files its text includes (file=), which resuming a run digests too.
    std::vector<std::string> includedFiles;
    std::vector<LandmarkDef> landmarks;
    std::vector<SegmentDef> segments;
    std::vector<JointDef> joints;

    /// Index into segments, or -1.
    int findSegment(const std::string& name) const;
    /// Index into landmarks, or -1.
    int findLandmark(const std::string& name) const;
    /// Markers every dynamic trial must hold: all technical-frame markers.
    std::vector<std::string> listDynamicMarkers() const;
    /// Markers the static trial must hold: the above plus every marker a
    /// landmark or anatomical frame refers to.
    std::vector<std::string> listStaticMarkers() const;
    /// Former names, kept only until kinematics.cpp switches to the list* names.
};

}  // namespace jointkin
