// The source document's technical-frame rule, with its axes named: three
// markers build the Lcs directly in every frame (calcThreeMarkerFrame,
// frames.h), the second along a chosen axis, the third in a chosen plane
// through that axis. Metres, Gcs. Notation: docs/notation.md.
#pragma once

#include <string>
#include <vector>

#include "jointkin/rotation_sequence.h"
#include "jointkin/rules.h"

namespace jointkin {

/// Three markers O (origin), A (axis marker), P (plane marker): the frame's
/// `axis` a points from O to A; P lies in the plane of a and `planeAxis` b, on
/// the +b side; the third axis c completes a right-handed frame. With a = x
/// and b = z this is the source document's rule: x = unit(A - O),
/// y = unit((P - O) x x), z = x x y. Every other choice is the same
/// construction with the axes relabelled, so degeneracy is judged alike.
class ThreeMarkerFrameRule final : public TechnicalFrameRule {
  public:
    /// `axis` and `planeAxis` must differ (asserted; the model reader checks
    /// it for users).
    ThreeMarkerFrameRule(std::string origin, std::string axisMarker, std::string planeMarker,
                         double minAngle_rad, Axis axis = Axis::X, Axis planeAxis = Axis::Z);
    const char* typeName() const override { return "ThreeMarkerFrame"; }
    const std::vector<std::string>& markerNames() const override { return markers_; }
    void calcPoses(const double* const* markers, long n, SimTK::Transform* X_GcsLcs,
                   unsigned char* flags) const override;
    /// The three axes as formulas of the markers, one per line, e.g.
    /// "x = unit(T1 - T2)".
    std::vector<std::string> describeAxes() const override;
    double getMinAngle() const { return minAngle_rad_; }
    Axis getAxis() const { return axis_; }
    Axis getPlaneAxis() const { return planeAxis_; }

  private:
    std::vector<std::string> markers_;  // origin, axis, plane
    double minAngle_rad_;
    double sinMinAngle_;
    Axis axis_, planeAxis_;
};
}  // namespace jointkin
