// The defaults of the rule interfaces (rules.h).
#include "jointkin/rules.h"

#include <algorithm>
#include <cmath>

#include "support/numbers.h"

namespace jointkin {

void TechnicalFrameRule::calcPosesWithResidual(const double* const* markers, long n,
                                               SimTK::Transform* X_GcsLcs, unsigned char* flags,
                                               double* fitResidual_m) const {
    calcPoses(markers, n, X_GcsLcs, flags);
    std::fill(fitResidual_m, fitResidual_m + n, kNaN);
}

std::shared_ptr<const TechnicalFrameRule> TechnicalFrameRule::calibrate(const MarkerTrial&) const {
    return nullptr;
}

std::vector<std::string> TechnicalFrameRule::describeAxes() const {
    return {};
}

// Each angle shifted by the multiple of 2 pi nearest `previous`.
void AngleConvention::calcNearestEquivalent(const double* q, const double* previous,
                                            double* nearest) const {
    for (int k = 0; k < 3; ++k)
        nearest[k] = q[k] + 2 * kPi * std::round((previous[k] - q[k]) / (2 * kPi));
}

}  // namespace jointkin
