// An anatomical frame built from markers in every frame, with no cluster and
// no calibration: the frame rule of a TrackedAnatomicalFrame. Its points are
// markers or fixed weighted sums of markers (a Midpoint or WeightedPoint of
// markers), its axes those of an AnatomicalFrame (calcRotationFromTwoAxes,
// frames.h). Metres, Gcs. Notation: docs/notation.md.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "jointkin/rotation_sequence.h"
#include "jointkin/rules.h"

namespace jointkin {

/// A point of the frame: p = sum_k weight_k * marker_k (the weights sum to 1).
struct TrackedPoint {
    std::string name;                           ///< as the model names it
    std::vector<std::pair<int, double>> terms;  ///< (index into markerNames(), weight)
};

/// A direction between two points (indices into the rule's points), or the
/// cross product (to - from) x (to2 - from2) when from2 >= 0.
struct TrackedAxis {
    Axis label = Axis::X;
    int from = -1, to = -1;
    int from2 = -1, to2 = -1;
};

/// Origin at a point; the primary axis exactly along its direction; the
/// secondary one in the plane of both directions, on the side of its own;
/// the third completing a right-handed frame. A frame where a point is NaN
/// is FrameMissingMarker; where a direction is shorter than 1e-9 m or the two
/// are within `minAngle` of parallel, FrameDegenerate.
class TrackedFrameRule final : public TechnicalFrameRule {
  public:
    TrackedFrameRule(std::vector<std::string> markers, std::vector<TrackedPoint> points, int origin,
                     TrackedAxis primary, TrackedAxis secondary, double minAngle_rad);
    const char* typeName() const override { return "TrackedAnatomicalFrame"; }
    const std::vector<std::string>& markerNames() const override { return markers_; }
    void calcPoses(const double* const* markers, long n, SimTK::Transform* X_GcsLcs,
                   unsigned char* flags) const override;
    std::vector<std::string> describeAxes() const override;

  private:
    SimTK::Vec3 calcDirection(const TrackedAxis& axis, const SimTK::Vec3* p) const;
    std::string describeDirection(const TrackedAxis& axis) const;

    std::vector<std::string> markers_;
    std::vector<TrackedPoint> points_;
    int origin_;
    TrackedAxis primary_, secondary_;
    double minAngle_rad_;
};

}  // namespace jointkin
