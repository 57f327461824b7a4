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

namespace jointkin {

struct MarkerTrial;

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

/// How a segment's technical frame (Lcs) is built from its cluster markers in
/// each sample. Subclasses are the frame rules the model language offers.
class TechnicalFrameRule {
  public:
    virtual ~TechnicalFrameRule() = default;
    /// XML element name of the rule, e.g. "ThreeMarkerFrame".
    virtual const char* typeName() const = 0;
    /// The cluster markers the rule reads, in the order calcPoses() expects.
    virtual const std::vector<std::string>& markerNames() const = 0;
    /// X_GcsLcs for frames [0, n): markers[k] points to marker k's positions
    /// (3 x n, column-major, metres in Gcs). Frames that cannot be built get a
    /// NaN pose and a FrameFlag; the others are unaffected.
    virtual void calcPoses(const double* const* markers, long n, SimTK::Transform* X_GcsLcs,
                           unsigned char* flags) const = 0;
    /// calcPoses() plus, per frame, the RMS distance (m) between the measured
    /// markers and the fitted cluster: NaN where the rule fits nothing (an
    /// exact construction such as ThreeMarkerFrame, the default) or the frame
    /// was not built.
    virtual void calcPosesWithResidual(const double* const* markers, long n,
                                       SimTK::Transform* X_GcsLcs, unsigned char* flags,
                                       double* fitResidual_m) const;
    /// Calibration hook, called once on the static trial (one frame, metres,
    /// Gcs; it holds every marker of markerNames()). A rule that needs a
    /// reference from the static posture (ClusterFitFrame: the cluster's shape)
    /// returns a calibrated copy, which dynamic trials then use; nullptr (the
    /// default) means this rule is used as it is. Throws Error naming the
    /// static file and the marker when the static trial cannot calibrate it.
    virtual std::shared_ptr<const TechnicalFrameRule> calibrate(
        const MarkerTrial& staticTrial) const;
};

/// The source document's rule: origin marker, x-axis marker, plane marker.
class ThreeMarkerFrameRule final : public TechnicalFrameRule {
  public:
    ThreeMarkerFrameRule(std::string origin, std::string axis, std::string plane,
                         double minAngle_rad);
    const char* typeName() const override { return "ThreeMarkerFrame"; }
    const std::vector<std::string>& markerNames() const override { return markers_; }
    void calcPoses(const double* const* markers, long n, SimTK::Transform* X_GcsLcs,
                   unsigned char* flags) const override;
    double getMinAngle() const { return minAngle_rad_; }

  private:
    std::vector<std::string> markers_;  // origin, axis, plane
    double minAngle_rad_;
    double sinMinAngle_;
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

/// How three raw angles are taken from a joint rotation R_ProxDist. The
/// built-in convention is an Euler/Cardan sequence; extension libraries add
/// others (registry.h).
class AngleConvention {
  public:
    virtual ~AngleConvention() = default;
    /// Raw angles (radians) of n joint rotations: q[3 * i + k] is angle k of R[i].
    virtual void calcAngles(const SimTK::Mat33* R_ProxDist, size_t n, double* q,
                            std::vector<double>& scratch) const = 0;
    /// True when one frame's raw angles q[0..2] lie within `margin_rad` of a
    /// configuration where the convention is singular (gimbal lock). `q` is
    /// as calcAngles() returns it (principal ranges).
    virtual bool isNearSingularity(const double* q, double margin_rad) const = 0;
    /// Of the angle triples that describe the same rotation as q, the one
    /// nearest `previous` (sum of squared differences), for continuous angle
    /// sets. The default shifts each angle by a multiple of 2 pi.
    virtual void calcNearestEquivalent(const double* q, const double* previous,
                                       double* nearest) const;
    /// Name/value pairs written as attributes of the angle dataset, e.g.
    /// {"sequence", "XYZ"}, {"rotation_type", "body-fixed"}.
    virtual std::vector<std::pair<std::string, std::string>> describe() const = 0;
    /// One line for people, e.g. "body-fixed XYZ".
    virtual std::string describeBriefly() const = 0;
};

/// An Euler/Cardan sequence (rotation_sequence.h): the source document's
/// formulas for Z-Y-X and X-Y-Z, and the ten other sequences alike.
class SequenceConvention final : public AngleConvention {
  public:
    explicit SequenceConvention(const RotationSequence& sequence) : sequence_(sequence) {}
    const RotationSequence& getSequence() const { return sequence_; }
    void calcAngles(const SimTK::Mat33* R_ProxDist, size_t n, double* q,
                    std::vector<double>& scratch) const override;
    bool isNearSingularity(const double* q, double margin_rad) const override;
    /// Besides 2 pi shifts, the sequence's second solution: (q1 + pi, pi - q2,
    /// q3 + pi) for Cardan, (q1 + pi, -q2, q3 + pi) for Euler sequences. Near
    /// gimbal lock only q1 + q3 (or q1 - q3) is defined, and the split between
    /// them may jump.
    void calcNearestEquivalent(const double* q, const double* previous,
                               double* nearest) const override;
    std::vector<std::pair<std::string, std::string>> describe() const override;
    std::string describeBriefly() const override;

  private:
    RotationSequence sequence_;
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
    std::vector<LandmarkDef> landmarks;
    std::vector<SegmentDef> segments;
    std::vector<JointDef> joints;

    /// Index into segments, or -1.
    int findSegment(const std::string& name) const;
    /// Index into landmarks, or -1.
    int findLandmark(const std::string& name) const;
    /// Markers every dynamic trial must hold: all technical-frame markers.
    std::vector<std::string> calcDynamicMarkers() const;
    /// Markers the static trial must hold: the above plus every marker a
    /// landmark or anatomical frame refers to.
    std::vector<std::string> calcStaticMarkers() const;
};

}  // namespace jointkin
