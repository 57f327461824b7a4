#include "jointkin/model.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace jointkin {

void TechnicalFrameRule::calcPosesWithResidual(const double* const* markers, long n,
                                               SimTK::Transform* X_GcsLcs, unsigned char* flags,
                                               double* fitResidual_m) const {
    calcPoses(markers, n, X_GcsLcs, flags);
    std::fill(fitResidual_m, fitResidual_m + n, std::numeric_limits<double>::quiet_NaN());
}

std::shared_ptr<const TechnicalFrameRule> TechnicalFrameRule::calibrate(const MarkerTrial&) const {
    return nullptr;
}

namespace {
// q shifted by the multiple of 2 pi nearest `previous`, angle by angle;
// returns the sum of squared differences that remain.
double shiftNearest(const double* q, const double* previous, double* shifted) {
    double distance = 0;
    for (int k = 0; k < 3; ++k) {
        shifted[k] = q[k] + 2 * SimTK::Pi * std::round((previous[k] - q[k]) / (2 * SimTK::Pi));
        distance += (shifted[k] - previous[k]) * (shifted[k] - previous[k]);
    }
    return distance;
}
}  // namespace

void AngleConvention::calcNearestEquivalent(const double* q, const double* previous,
                                            double* nearest) const {
    shiftNearest(q, previous, nearest);
}

ThreeMarkerFrameRule::ThreeMarkerFrameRule(std::string origin, std::string axis, std::string plane,
                                           double minAngle_rad)
    : markers_{std::move(origin), std::move(axis), std::move(plane)},
      minAngle_rad_(minAngle_rad),
      sinMinAngle_(std::sin(minAngle_rad)) {}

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
    const double alternative[3] = {q[0] + SimTK::Pi, sequence_.isEuler() ? -q[1] : SimTK::Pi - q[1],
                                   q[2] + SimTK::Pi};
    double first[3], second[3];
    const double d1 = shiftNearest(q, previous, first);
    const double d2 = shiftNearest(alternative, previous, second);
    std::copy(d2 < d1 ? second : first, (d2 < d1 ? second : first) + 3, nearest);
}

std::vector<std::pair<std::string, std::string>> SequenceConvention::describe() const {
    return {{"convention", "Euler/Cardan sequence"},
            {"sequence", sequence_.axesName()},
            {"rotation_type", sequence_.typeName()}};
}

std::string SequenceConvention::describeBriefly() const {
    return std::string(sequence_.typeName()) + " " + sequence_.axesName();
}

const RotationSequence* AngleSetDef::findSequence() const {
    const auto* s = dynamic_cast<const SequenceConvention*>(convention.get());
    return s ? &s->getSequence() : nullptr;
}

const char* toString(Side side) {
    switch (side) {
        case Side::Right:
            return "right";
        case Side::Left:
            return "left";
        case Side::None:
            return "none";
    }
    return "none";
}

int Model::findSegment(const std::string& segmentName) const {
    for (size_t s = 0; s < segments.size(); ++s)
        if (segments[s].name == segmentName) return static_cast<int>(s);
    return -1;
}

int Model::findLandmark(const std::string& landmarkName) const {
    for (size_t l = 0; l < landmarks.size(); ++l)
        if (landmarks[l].name == landmarkName) return static_cast<int>(l);
    return -1;
}

namespace {
void addUnique(std::vector<std::string>& names, const std::string& name) {
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
}
}  // namespace

std::vector<std::string> Model::calcDynamicMarkers() const {
    std::vector<std::string> names;
    for (const SegmentDef& s : segments)
        for (const std::string& m : s.technical->markerNames()) addUnique(names, m);
    return names;
}

std::vector<std::string> Model::calcStaticMarkers() const {
    std::vector<std::string> names = calcDynamicMarkers();
    auto addPoint = [&](const std::string& point) {
        if (!point.empty() && findLandmark(point) < 0) addUnique(names, point);
    };
    for (const LandmarkDef& l : landmarks)
        for (const std::string& p : l.points) addPoint(p);
    for (const SegmentDef& s : segments) {
        const AnatomicalFrameDef& a = s.anatomical;
        for (const std::string* p :
             {&a.origin, &a.primary.from, &a.primary.to, &a.primary.from2, &a.primary.to2,
              &a.secondary.from, &a.secondary.to, &a.secondary.from2, &a.secondary.to2})
            addPoint(*p);
    }
    return names;
}

}  // namespace jointkin
