// Euler/Cardan sequences as an angle convention (sequence_convention.h).
#include "jointkin/sequence_convention.h"
#include "support/numbers.h"

#include <algorithm>

namespace jointkin {
namespace {
double calcSquaredDistance(const double* a, const double* b) {
    double distance = 0;
    for (int k = 0; k < 3; ++k) distance += (a[k] - b[k]) * (a[k] - b[k]);
    return distance;
}
}  // namespace

void SequenceConvention::calcAngles(const SimTK::Mat33* R_ProxDist, size_t n, double* q,
                                    std::vector<double>& scratch) const {
    calcSequenceAnglesBatch(R_ProxDist, n, sequence_, q, scratch);
}

bool SequenceConvention::isNearSingularity(const double* q, double margin_rad) const {
    return isNearGimbalLock(q[1], sequence_, margin_rad);
}

void SequenceConvention::calcNearestEquivalent(const double* q, const double* previous,
                                               double* nearest) const {
    // R_a1(q1 + pi) R_a2(pi - q2) R_a3(q3 + pi) = R_a1(q1) R_a2(q2) R_a3(q3) for
    // a Cardan sequence: a half-turn about a1 reverses a2, and two half-turns
    // about a1 and a3 make one about a2. For an Euler sequence (a3 = a1) the
    // half-turns about a1 reverse a2 and cancel. Space-fixed sequences are the
    // body-fixed ones read backwards, which leaves the pattern unchanged.
    const double alternative[3] = {q[0] + kPi, sequence_.isEuler() ? -q[1] : kPi - q[1],
                                   q[2] + kPi};
    double first[3], second[3];
    AngleConvention::calcNearestEquivalent(q, previous, first);
    AngleConvention::calcNearestEquivalent(alternative, previous, second);
    const double* nearer =
        calcSquaredDistance(second, previous) < calcSquaredDistance(first, previous) ? second
                                                                                     : first;
    std::copy(nearer, nearer + 3, nearest);
}

std::vector<std::pair<std::string, std::string>> SequenceConvention::describe() const {
    return {{"convention", "Euler/Cardan sequence"},
            {"sequence", sequence_.axesName()},
            {"rotation_type", sequence_.typeName()}};
}

std::string SequenceConvention::describeBriefly() const {
    return std::string(sequence_.typeName()) + " " + sequence_.axesName();
}

}  // namespace jointkin
