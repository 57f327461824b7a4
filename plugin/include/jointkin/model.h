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

/// Where a model item was declared, for error messages.
struct SourceLocation {
    std::string file;
    int line = 0;
};

/// A point of the static trial: a marker, or a landmark derived from points.
/// Landmarks are evaluated once, in the static trial (metres, Gcs).
struct LandmarkDef {
    enum class Kind {
        Midpoint,  ///< mean of `points`
    };
    std::string name;
    Kind kind = Kind::Midpoint;
    std::vector<std::string> points;  ///< marker or earlier landmark names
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

/// A direction from one point to another (marker or landmark names).
struct AxisDef {
    Axis label = Axis::X;  ///< which axis of the frame this direction defines
    std::string from, to;
    SourceLocation where;
};

/// The anatomical frame (Acs) of a segment in the static trial: origin at a
/// point, the primary axis exactly along its direction, the secondary axis
/// orthogonalised against it, the third completing a right-handed set.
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

enum class Side { None, Right, Left };
const char* toString(Side side);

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
    /// configuration where the convention is singular (gimbal lock).
    virtual bool isNearSingularity(const double* q, double margin_rad) const = 0;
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
