// The built-in angle convention: an Euler/Cardan sequence. Radians.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "jointkin/rotation_sequence.h"
#include "jointkin/rules.h"

namespace jointkin {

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
}  // namespace jointkin
