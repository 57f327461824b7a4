// The two kinds of rule a model is made of, and what extension libraries
// implement to add their own: how a segment's technical frame is built from
// its markers (TechnicalFrameRule) and how three raw angles are taken from a
// joint rotation (AngleConvention). Each built-in has a file of its own:
// three_marker_frame.h, cluster_fit_frame.h, sequence_convention.h; the
// document types that build them are registered in documents/model_types.cpp.
// Metres and radians. Notation: docs/notation.md.
#pragma once

#include <SimTKcommon.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace jointkin {

struct MarkerTrial;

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
    /// The frame's origin and axes as formulas of the markers, one line
    /// each, for people (`jointkin info MODEL.xml`); empty (the default) if
    /// the rule does not say.
    virtual std::vector<std::string> describeAxes() const;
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

}  // namespace jointkin
