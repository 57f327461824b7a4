// The source document's technical-frame rule: three markers build the Lcs
// directly in every frame (calcThreeMarkerFrame, frames.h). Metres, Gcs.
// Notation: docs/notation.md.
#pragma once

#include <string>
#include <vector>

#include "jointkin/rules.h"

namespace jointkin {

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
}  // namespace jointkin
